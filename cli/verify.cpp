// `cafes verify`: placeholder until the command lands.
#include <iostream>

#include "cli/commands.hpp"

namespace cafes::cli {

void setup_verify(CLI::App& app, Context& ctx) {
  auto* sub = app.add_subcommand("verify", "(not yet available)");
  sub->callback([&ctx] {
    std::cerr << "cafes verify: not yet available\n";
    ctx.exit_code = 2;
  });
}

}  // namespace cafes::cli
