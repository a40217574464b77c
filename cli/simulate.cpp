// `cafes simulate`: placeholder until the command lands.
#include <iostream>

#include "cli/commands.hpp"

namespace cafes::cli {

void setup_simulate(CLI::App& app, Context& ctx) {
  auto* sub = app.add_subcommand("simulate", "(not yet available)");
  sub->callback([&ctx] {
    std::cerr << "cafes simulate: not yet available\n";
    ctx.exit_code = 2;
  });
}

}  // namespace cafes::cli
