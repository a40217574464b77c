#include "tests/support/cli_util.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <thread>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <optional>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace cafes::test {

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}
}  // namespace

std::string temp_dir() {
  static std::atomic<int> counter{0};
  const auto dir = std::filesystem::temp_directory_path() /
                   ("cafes-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

void write_file(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << content;
}

std::string read_file(const std::string& path) { return slurp(path); }

bool file_exists(const std::string& path) { return std::filesystem::exists(path); }

std::string source_path(const std::string& relative) { return std::string(CAFES_SOURCE_DIR) + "/" + relative; }

namespace {

/// Starts `cafes` with `args`, stdin from `stdin_text`, stdout and stderr to files in `dir`.
pid_t spawn_cafes(const std::string& dir, const std::vector<std::string>& args, const std::string& stdin_text) {
  const std::string in_path = dir + "/stdin", out_path = dir + "/stdout", err_path = dir + "/stderr";
  write_file(in_path, stdin_text);
  std::vector<std::string> argv_s{CAFES_EXE};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, in_path.c_str(), O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid;
  const int rc = posix_spawn(&pid, CAFES_EXE, &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + std::string(CAFES_EXE));
  return pid;
}

CliResult finish(const std::string& dir, pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  CliResult r{WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), slurp(dir + "/stdout"),
              slurp(dir + "/stderr")};
  std::filesystem::remove_all(dir);
  return r;
}

}  // namespace

CliResult run_cafes(const std::vector<std::string>& args, const std::string& stdin_text) {
  const std::string dir = temp_dir();
  return finish(dir, spawn_cafes(dir, args, stdin_text));
}

namespace {

/// The OR of the signal masks `fields` (e.g. "SigPnd:") of /proc/PID/status (Linux), or
/// nothing when the process is gone or has ended (a zombie).
std::optional<unsigned long long> signal_mask(pid_t pid, std::initializer_list<const char*> fields) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  bool seen = false;
  unsigned long long mask = 0;
  while (std::getline(status, line)) {
    if (line.rfind("State:", 0) == 0 && line.find('Z') != std::string::npos) return std::nullopt;
    for (const char* f : fields) {
      const std::size_t n = std::char_traits<char>::length(f);
      if (line.compare(0, n, f) == 0) {
        seen = true;
        mask |= std::stoull(line.substr(n), nullptr, 16);
      }
    }
  }
  if (!seen) return std::nullopt;
  return mask;
}

/// Waits (up to 10 s) until `sig` is no longer pending for `pid`, i.e. its handler has been
/// entered; a signal sent after that is delivered on its own, never merged with `sig`.
void wait_delivered(pid_t pid, int sig) {
  const unsigned long long bit = 1ULL << (sig - 1);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < until) {
    const auto pending = signal_mask(pid, {"SigPnd:", "ShdPnd:"});
    if (!pending || !(*pending & bit)) return;  // delivered, or the process is gone
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

/// Waits (up to 60 s) until `pid` catches `sig` (SigCgt): the program has installed its
/// handler, however slowly it starts (a sanitizer build on a busy machine takes seconds).
void wait_caught(pid_t pid, int sig) {
  const unsigned long long bit = 1ULL << (sig - 1);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < until) {
    const auto caught = signal_mask(pid, {"SigCgt:"});
    if (!caught || (*caught & bit)) return;  // caught, or the process is gone
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace

CliResult run_cafes_signalled(const std::vector<std::string>& args, const std::vector<int>& signals, double delay_s,
                              double* after_signal_s) {
  const std::string dir = temp_dir();
  const pid_t pid = spawn_cafes(dir, args, "");
  std::chrono::steady_clock::time_point first{};
  for (std::size_t k = 0; k < signals.size(); ++k) {
    if (k == 0) {
      wait_caught(pid, signals[k]);
      std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
      first = std::chrono::steady_clock::now();
    } else {
      wait_delivered(pid, signals[k - 1]);
    }
    ::kill(pid, signals[k]);
  }
  CliResult r = finish(dir, pid);
  if (after_signal_s) *after_signal_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - first).count();
  return r;
}

}  // namespace cafes::test
