#pragma once
// The benches' command lines: CLI11 with the convention of `cafes` (--help: the usage, exit 0;
// a bad or unknown argument: the reason, exit 2). Validators check values at parse time.
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cafes/planner/motion/plan.hpp"
#include "cli/options.hpp"  // the numeric validators of `cafes`

namespace cafes::bench {

/// The planning benches' common options: the time limits (`names`, e.g. "--time-limits"; comma-
/// separated, each > 0), the planner seed and the searches side by side.
inline void add_plan_options(CLI::App& app, const std::string& names, std::vector<double>& limits,
                             unsigned long long& seed, int& threads) {
  app.add_option(names, limits, "time limits, s (comma-separated)")->delimiter(',')->check(cli::positive_number());
  app.add_option("--seed", seed, "planner seed");
  app.add_option("--threads", threads, "searches side by side")->check(CLI::Range(1, kMaxPlanThreads));
}

/// Parses `argv` into `app`'s options: nothing to go on, or the exit code to return.
inline std::optional<int> parse_args(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  return std::nullopt;
}

}  // namespace cafes::bench
