// run_cli (tests/fuzz/fuzz_support.hpp): the commands in-process.
#include "cli/commands.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace cafes::fuzz {

int run_cli(const std::vector<std::string>& args) {
  init();
  CLI::App app{"cafes"};
  app.require_subcommand(1);
  cli::Context ctx;
  cli::setup_sag(app, ctx);
  cli::setup_scale(app, ctx);
  cli::setup_plan(app, ctx);
  cli::setup_verify(app, ctx);
  cli::setup_simulate(app, ctx);
  cli::setup_design(app, ctx);
  std::vector<const char*> argv{"cafes"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  const int code = cli::run(app, ctx, static_cast<int>(argv.size()), argv.data());
  if (code != 0 && code != 1 && code != 2) bug("exit code " + std::to_string(code));
  return code;
}

}  // namespace cafes::fuzz
