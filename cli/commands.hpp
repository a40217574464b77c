#pragma once
/// One file per subcommand (cli/<name>.cpp), each with an options struct, a setup
/// function that registers it with CLI11 and a run function. `main` only wires.
#include <CLI/CLI.hpp>

namespace cafes::cli {

/// The selected subcommand's exit code is stored here by its callback.
struct Context {
  int exit_code = 0;
};

void setup_sag(CLI::App& app, Context& ctx);
void setup_scale(CLI::App& app, Context& ctx);
void setup_plan(CLI::App& app, Context& ctx);
void setup_verify(CLI::App& app, Context& ctx);
void setup_simulate(CLI::App& app, Context& ctx);
void setup_design(CLI::App& app, Context& ctx);
void setup_plan_house(CLI::App& app, Context& ctx);
void setup_twin(CLI::App& app, Context& ctx);
void setup_execute(CLI::App& app, Context& ctx);
void setup_calibrate(CLI::App& app, Context& ctx);

/// Parses the command line into `app` (its subcommands set up), runs the selected
/// subcommand and returns the exit code; adds the global `--strict`. Every error is
/// mapped here: CLI usage and InputError 2, Infeasible 1, anything else 3.
int run(CLI::App& app, Context& ctx, int argc, const char* const* argv);

}  // namespace cafes::cli
