#pragma once
/// Running the built `cafes` executable from tests.
#include <string>
#include <vector>

namespace cafes::test {

struct CliResult {
  int exit_code;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Runs `cafes` with `args` (no shell: each argument passed as is), optional stdin text.
CliResult run_cafes(const std::vector<std::string>& args, const std::string& stdin_text = "");

/// Runs `cafes` with `args`, sends `signals` (the first `delay_s` after the program has
/// installed its handler for it, each later one as soon as the previous one has been
/// delivered; stdin empty) and waits for it to end.
/// `after_signal_s` receives the time from the first signal to the exit.
CliResult run_cafes_signalled(const std::vector<std::string>& args, const std::vector<int>& signals, double delay_s,
                              double* after_signal_s = nullptr);

/// A fresh empty directory under the system temp dir, unique per call.
std::string temp_dir();
/// Writes `content` to `path`.
void write_file(const std::string& path, const std::string& content);
std::string read_file(const std::string& path);
bool file_exists(const std::string& path);
/// Path of a file in the source tree ("data/rigs/epfl-1.5m.json").
std::string source_path(const std::string& relative);

}  // namespace cafes::test
