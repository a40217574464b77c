#pragma once
// The benches' command lines: CLI11 with the convention of `cafes` (--help: the usage, exit 0;
// a bad or unknown argument: the reason, exit 2). Validators check values at parse time.
#include <optional>

#include <CLI/CLI.hpp>

#include "cli/options.hpp"  // the numeric validators of `cafes`

namespace cafes::bench {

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
