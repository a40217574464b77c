// The `cafes` executable: wires the subcommands; cli/run.cpp parses the command line
// and maps errors to exit codes (0 success, 1 negative answer, 2 bad input or usage,
// 3 internal error).
#include "cli/commands.hpp"
#include "cafes/core/cancel.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cafes: planner for cable-driven collaborative floating end-effectors"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "cafes 0.1.0");
  cafes::cli::Context ctx;
  cafes::cli::setup_sag(app, ctx);
  cafes::cli::setup_scale(app, ctx);
  cafes::cli::setup_plan(app, ctx);
  cafes::cli::setup_verify(app, ctx);
  cafes::cli::setup_simulate(app, ctx);
  cafes::cli::setup_design(app, ctx);
  cafes::cli::setup_twin(app, ctx);
  cafes::cli::setup_execute(app, ctx);
  cafes::install_interrupt_handlers();
  return cafes::cli::run(app, ctx, argc, argv);
}
