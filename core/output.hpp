#pragma once
/// Writing results so that `-o` is safe to point anywhere.
///
/// A command names its outputs when it starts: OutputFiles checks every path then,
/// before any work (InputError, exit 2: a directory, a directory that does not exist, a
/// file it may not replace), and writes them all at the end, together or not at all.
/// Where an output goes:
///
///  - "-": stdout.
///  - a symbolic link: its target (the link stays a link).
///  - a device, FIFO or socket (`/dev/null`, `/dev/stdout`, a named pipe): written
///    through in place; nothing is created, renamed or replaced (`-o /dev/null` discards).
///  - a regular file, or a new name in an existing directory: written to a temporary
///    file in the same directory, then renamed over the target in one step, keeping the
///    old file's permission bits (and, for root, its owner). A file without write
///    permission is refused, also for root; a run that fails never touches it.
///
/// Several outputs of one command (JSON + SVG + CSV): all files are first written to
/// temporary files (any failure removes them all; nothing changes), then the streams
/// (stdout, devices) are written, then every file is renamed into place with signals
/// held back, so that they appear together or not at all. Temporary files are removed
/// on every exit path, SIGINT, SIGTERM, SIGHUP, SIGQUIT and SIGPIPE included: signals at
/// their default action remove them before the process ends; with the interruption
/// handlers of core/cancel.hpp installed, a second SIGINT/SIGTERM removes them before it
/// ends the process. What a first one does is the command's choice (OnSignal).
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cafes/core/shortest_numbers.hpp"

namespace cafes {

/// What a first SIGINT/SIGTERM (core/cancel.hpp) does to the writing.
enum class OnSignal {
  /// Nothing is written: write() throws Interrupted (exit 130) when the signal has
  /// arrived, also while it waits for a FIFO's reader or is inside a write to a stream.
  stop,
  /// Everything is written regardless: for a command that reports what it did up to the
  /// signal (`plan`'s best schedule, `execute`'s and `twin`'s logs). A second signal
  /// still ends the process at once.
  finish,
};

class OutputFiles {
 public:
  struct Request {
    std::string option;  ///< names the output in messages ("-o", "--svg")
    std::string path;    ///< empty: not requested
  };
  /// Checks every requested path now (InputError naming the option when one cannot be
  /// written, or two name the same file).
  explicit OutputFiles(std::vector<Request> requests, OnSignal on_signal = OnSignal::stop);
  /// True when the i-th output was requested.
  bool requested(std::size_t i) const { return !requests_.at(i).path.empty(); }
  /// Writes contents[i] to the i-th output (outputs not requested are skipped), all or
  /// nothing as described above. Throws InputError naming the option on a write failure.
  void write(const std::vector<std::string>& contents) const;

 private:
  std::vector<Request> requests_;
  OnSignal on_signal_;
};

/// One output, checked and written now ("-" = stdout). Throws InputError.
void write_output(const std::string& path, const std::string& content, OnSignal on_signal = OnSignal::stop);

/// Throws std::logic_error (an internal error, exit 3) naming the JSON path of the first
/// number in `doc` that is NaN or infinite: nlohmann would write it as null where the
/// format says number.
template <class Json>
void expect_finite_numbers(const Json& doc) {
  std::vector<std::pair<const Json*, std::string>> stack{{&doc, "$"}};
  while (!stack.empty()) {
    auto [node, path] = std::move(stack.back());
    stack.pop_back();
    if (node->is_number_float()) {
      const double x = node->template get<double>();
      if (!std::isfinite(x)) throw std::logic_error("output " + path + " is not a finite number (" + std::to_string(x) + ")");
    } else if (node->is_object()) {
      for (auto it = node->begin(); it != node->end(); ++it) stack.emplace_back(&*it, path + "." + it.key());
    } else if (node->is_array()) {
      for (std::size_t i = 0; i < node->size(); ++i) stack.emplace_back(&(*node)[i], path + "[" + std::to_string(i) + "]");
    }
  }
}

/// The text of an output document: the finite-number check, then `doc.dump(indent)` with
/// every floating-point number in its shortest round-trip form (`shortest_numbers`), and a
/// newline.
template <class Json>
std::string json_text(const Json& doc, int indent = 2) {
  expect_finite_numbers(doc);
  return shortest_numbers(doc.dump(indent)) + "\n";
}

}  // namespace cafes
