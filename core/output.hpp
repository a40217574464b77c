#pragma once
/// Writing results: every output file is written atomically (temp file + rename), so a
/// failed run never leaves a half-written file. "-" means stdout.
#include <string>

namespace cafes {

/// Writes `content` to `path` atomically; "-" writes to stdout. Throws
/// std::runtime_error when the file cannot be written.
void write_output(const std::string& path, const std::string& content);

}  // namespace cafes
