// The `cafes` executable: wires the subcommands; cli/run.cpp parses the command line
// and maps errors to exit codes (0 success, 1 negative answer, 2 bad input or usage,
// 3 internal error).
#include "cli/commands.hpp"
#include "cafes/core/cancel.hpp"
#include "cafes/core/version.hpp"

namespace {

/// `cafes --version`: the program's version and those of the libraries it was built with.
std::string version_text() {
  const cafes::BuildInfo& b = cafes::build_info();
  return std::string("cafes ") + b.cafes + "\nIpopt " + b.ipopt + "\nNLopt " + b.nlopt + "\nCGAL " + b.cgal +
         "\nEigen " + b.eigen + "\nBoost " + b.boost + "\nnlohmann/json " + b.nlohmann_json;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cafes: planner for cable-driven collaborative floating end-effectors"};
  app.require_subcommand(1);
  app.set_version_flag("--version", version_text());
  cafes::cli::Context ctx;
  cafes::cli::setup_sag(app, ctx);
  cafes::cli::setup_scale(app, ctx);
  cafes::cli::setup_plan(app, ctx);
  cafes::cli::setup_verify(app, ctx);
  cafes::cli::setup_simulate(app, ctx);
  cafes::cli::setup_design(app, ctx);
  cafes::cli::setup_plan_house(app, ctx);
  cafes::cli::setup_twin(app, ctx);
  cafes::cli::setup_execute(app, ctx);
  cafes::cli::setup_calibrate(app, ctx);
  cafes::install_interrupt_handlers();
  return cafes::cli::run(app, ctx, argc, argv);
}
