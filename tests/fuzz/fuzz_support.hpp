#pragma once
/// Shared by the fuzz targets (tests/fuzz/fuzz_*.cpp): each target is a libFuzzer
/// `LLVMFuzzerTestOneInput`. An input may be refused (InputError, exit 2) or be an answer
/// (Infeasible, exit 1); anything else — a crash, a sanitizer report, an exception that
/// is not one of those, exit 3 — is a bug, reported by aborting.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace cafes::fuzz {

/// Sets up the process once: stdin from /dev/null, warnings and the commands' summaries
/// silenced (unless CAFES_FUZZ_VERBOSE is set), a private directory for inputs (with `rigs/`, `greenhouses/` and
/// `designs/` linking to the bundled ones, so that a scenario's "../rigs/NAME.json" resolves, and a house task
/// list's greenhouse and design).
void init();

/// Writes the input to `<private dir>/<name>` (e.g. "scenarios/input.json"); returns its path.
std::string input_file(const std::uint8_t* data, std::size_t size, const std::string& name = "input.json");

/// A path in the private directory for an output ("out.json"); the commands write real
/// files there (atomically), as they do for a user.
std::string output_file(const std::string& name);

/// A bundled file by its path in the source tree ("data/scenarios/mixed-mode-lab.json").
std::string bundled(const std::string& relative);

/// Runs the library code `f` on the input text: InputError and Infeasible are answers,
/// any other exception aborts.
void expect_answer(const std::function<void()>& f);

/// Reports a bug (on stderr) and aborts, so that the fuzzer keeps the input.
[[noreturn]] void bug(const std::string& what);

/// Runs `cafes ARGS...` in-process; aborts unless the exit code is 0, 1 or 2.
int run_cli(const std::vector<std::string>& args);

}  // namespace cafes::fuzz
