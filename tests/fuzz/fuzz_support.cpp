#include "tests/fuzz/fuzz_support.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cafes/core/error.hpp"
#include "cafes/core/plausible.hpp"

namespace cafes::fuzz {

namespace {

std::string g_dir;

struct NullBuffer : std::streambuf {
  int overflow(int c) override { return c; }
  std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};

}  // namespace

void bug(const std::string& what) {
  std::fprintf(stderr, "fuzz target: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

void init() {
  if (!g_dir.empty()) return;
  const int null = ::open("/dev/null", O_RDONLY);
  if (null >= 0) ::dup2(null, 0), ::close(null);  // a rig path of /dev/stdin must not wait for a terminal
  if (!std::getenv("CAFES_FUZZ_VERBOSE")) {
    set_warning_handler([](const std::string&, const std::string&) {});
    // Never destroyed: the standard streams are flushed after every static object is gone.
    static NullBuffer* const null_buffer = new NullBuffer;
    std::cerr.rdbuf(null_buffer);
    std::cout.rdbuf(null_buffer);
  }
  const auto base = std::filesystem::temp_directory_path() / ("cafes-fuzz-" + std::to_string(::getpid()));
  std::filesystem::create_directories(base / "scenarios");
  std::filesystem::create_directories(base / "houses");
  std::error_code ignored;
  for (const char* dir : {"rigs", "greenhouses", "designs"})
    std::filesystem::create_directory_symlink(bundled(std::string("data/") + dir), base / dir, ignored);
  g_dir = base.string();
  std::atexit([] {
    std::error_code e;
    std::filesystem::remove_all(g_dir, e);
  });
}

std::string input_file(const std::uint8_t* data, std::size_t size, const std::string& name) {
  init();
  const std::string path = g_dir + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out.flush()) bug("cannot write " + path);
  return path;
}

std::string output_file(const std::string& name) {
  init();
  return g_dir + "/" + name;
}

std::string bundled(const std::string& relative) { return std::string(CAFES_SOURCE_DIR) + "/" + relative; }

void expect_answer(const std::function<void()>& f) {
  init();
  try {
    f();
  } catch (const InputError&) {
  } catch (const Infeasible&) {
  } catch (const std::exception& e) {
    bug(std::string("internal error: ") + e.what());
  }
}

}  // namespace cafes::fuzz
