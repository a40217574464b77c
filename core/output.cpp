#include "cafes/core/output.hpp"

#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>
#include <iostream>

#include "cafes/core/cancel.hpp"
#include "cafes/core/error.hpp"

namespace cafes {

namespace {

// ---- temporary files, removed by a signal handler too ---------------------------------

constexpr int kMaxTemps = 16;
char g_temp_path[kMaxTemps][PATH_MAX];
volatile std::sig_atomic_t g_temp_used[kMaxTemps];

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE};

void remove_temps() {
  for (int i = 0; i < kMaxTemps; ++i) {
    if (g_temp_used[i]) ::unlink(g_temp_path[i]);
  }
}

extern "C" void remove_temps_and_reraise(int sig) {
  remove_temps();
  ::signal(sig, SIG_DFL);
  ::raise(sig);  // delivered with the default action once this handler returns
}

/// While alive: the signals still at their default action remove the registered
/// temporary files before they end the process, and so does the interruption handler's
/// abort on a second signal (core/cancel.hpp); on destruction every temporary file still
/// registered is removed and the handlers are restored.
class TempFiles {
 public:
  TempFiles() {
    on_abort(remove_temps);
    for (int sig : kSignals) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL || (old.sa_flags & SA_SIGINFO)) continue;
      struct sigaction sa {};
      sa.sa_handler = remove_temps_and_reraise;
      sigemptyset(&sa.sa_mask);
      for (int other : kSignals) sigaddset(&sa.sa_mask, other);
      ::sigaction(sig, &sa, nullptr);
      installed_.push_back(sig);
    }
  }
  ~TempFiles() {
    for (int i = 0; i < kMaxTemps; ++i) {
      if (g_temp_used[i]) {
        ::unlink(g_temp_path[i]);
        g_temp_used[i] = 0;
      }
    }
    for (int sig : installed_) ::signal(sig, SIG_DFL);
    on_abort(nullptr);
  }
  TempFiles(const TempFiles&) = delete;
  TempFiles& operator=(const TempFiles&) = delete;

  /// Creates a temporary file next to `target`; returns its descriptor and slot.
  std::pair<int, int> create(const std::string& target, const std::string& option) {
    int slot = 0;
    while (slot < kMaxTemps && g_temp_used[slot]) ++slot;
    if (slot == kMaxTemps) throw std::logic_error("more than 16 output files at once");
    const std::string::size_type slash = target.rfind('/');
    const std::string dir = slash == std::string::npos ? "" : target.substr(0, slash + 1);
    const std::string name = slash == std::string::npos ? target : target.substr(slash + 1);
    const std::string pattern = dir + "." + name + ".tmp-XXXXXX";
    if (pattern.size() >= PATH_MAX) throw InputError(option, target + ": the path is too long");
    std::memcpy(g_temp_path[slot], pattern.c_str(), pattern.size() + 1);
    // Registered before it exists, so that a signal right after creation removes it.
    g_temp_used[slot] = 1;
    const int fd = ::mkstemp(g_temp_path[slot]);
    if (fd < 0) {
      const int err = errno;
      g_temp_used[slot] = 0;
      throw InputError(option, target + ": cannot create a temporary file next to it: " + std::strerror(err));
    }
    return {fd, slot};
  }
  const char* path(int slot) const { return g_temp_path[slot]; }
  /// The file was renamed into place: nothing to remove any more.
  void release(int slot) { g_temp_used[slot] = 0; }

 private:
  std::vector<int> installed_;
};

/// Holds back the signals above in this thread while alive.
class SignalsHeld {
 public:
  SignalsHeld() {
    sigset_t set;
    sigemptyset(&set);
    for (int sig : kSignals) sigaddset(&set, sig);
    ::pthread_sigmask(SIG_BLOCK, &set, &old_);
  }
  ~SignalsHeld() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  SignalsHeld(const SignalsHeld&) = delete;
  SignalsHeld& operator=(const SignalsHeld&) = delete;

 private:
  sigset_t old_;
};

// ---- where an output goes ---------------------------------------------------------------

enum class Kind { stdout_stream, stream, file };

struct Target {
  Kind kind;
  std::string path;  ///< after following symbolic links
  bool exists = false;
  struct stat st {};
};

std::string directory_of(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string errno_text(int err) {
  switch (err) {
    case EACCES: return "permission denied";
    case EROFS: return "read-only file system";
    case ENOTDIR: return "a component of the path is not a directory";
    default: return std::strerror(err);
  }
}

Target resolve(const OutputFiles::Request& r) {
  if (r.path == "-") return {Kind::stdout_stream, "-"};
  const std::string& given = r.path;
  std::string p = given;
  for (int hops = 0;; ++hops) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0) {
      if (errno != ENOENT && errno != ENOTDIR) {
        throw InputError(r.option, given + ": cannot write there: " + errno_text(errno));
      }
      // A new file: its directory must exist and take new files.
      const std::string dir = directory_of(p);
      struct stat ds {};
      if (::stat(dir.c_str(), &ds) != 0) {
        throw InputError(r.option, given + ": cannot write there: the directory " + dir +
                                       (errno == ENOENT ? " does not exist" : ": " + errno_text(errno)));
      }
      if (!S_ISDIR(ds.st_mode)) throw InputError(r.option, given + ": cannot write there: " + dir + " is not a directory");
      if (::access(dir.c_str(), W_OK | X_OK) != 0) {
        throw InputError(r.option, given + ": cannot create files in " + dir + ": " + errno_text(errno));
      }
      return {Kind::file, p, false, {}};
    }
    if (S_ISLNK(st.st_mode)) {
      if (hops >= 40) throw InputError(r.option, given + ": too many levels of symbolic links");
      char buf[PATH_MAX];
      const ssize_t n = ::readlink(p.c_str(), buf, sizeof buf - 1);
      if (n < 0) throw InputError(r.option, given + ": cannot read the link: " + errno_text(errno));
      const std::string link(buf, static_cast<std::size_t>(n));
      p = !link.empty() && link[0] == '/' ? link : directory_of(p) + "/" + link;
      continue;
    }
    if (S_ISDIR(st.st_mode)) throw InputError(r.option, given + " is a directory; give a file name");
    if (!S_ISREG(st.st_mode)) {
      if (::access(p.c_str(), W_OK) != 0) throw InputError(r.option, given + ": cannot write: " + errno_text(errno));
      return {Kind::stream, p, true, st};
    }
    // An existing regular file: it must be writable (also for root, who could replace
    // anything: no write bit at all means the owner wants it kept), and its directory
    // must take the temporary file.
    if ((st.st_mode & 0222) == 0 || ::access(p.c_str(), W_OK) != 0) {
      throw InputError(r.option, given + ": the file is not writable (permission denied); it is left as it is");
    }
    const std::string dir = directory_of(p);
    if (::access(dir.c_str(), W_OK | X_OK) != 0) {
      throw InputError(r.option, given + ": cannot replace it: no permission to create files in " + dir);
    }
    return {Kind::file, p, true, st};
  }
}

/// Opens a device or FIFO for writing; -1 with errno on failure. A FIFO nobody reads yet
/// is waited for, looking every 20 ms (with OnSignal::stop) whether a signal asked to stop
/// (core/cancel.hpp): a blocking open would miss a signal that arrives just before it and
/// wait for ever.
int open_stream(const Target& t, OnSignal on_signal) {
  for (;;) {
    if (on_signal == OnSignal::stop) throw_if_interrupted();
    const int fd = ::open(t.path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
    if (fd >= 0) {
      const int flags = ::fcntl(fd, F_GETFL);
      if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);  // written through, blocking
      return fd;
    }
    if (errno == EINTR) continue;
    if (errno != ENXIO || !S_ISFIFO(t.st.st_mode)) return -1;  // ENXIO on a FIFO: no reader yet
    const struct timespec wait {0, 20'000'000};
    ::nanosleep(&wait, nullptr);
  }
}

void write_all(int fd, const std::string& content, const std::string& option, const std::string& path,
               OnSignal on_signal) {
  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) {
        // a signal to stop (core/cancel.hpp): nothing is committed yet
        if (on_signal == OnSignal::stop) throw_if_interrupted();
        continue;
      }
      throw InputError(option, path + ": write failed: " + errno_text(errno));
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
}

mode_t new_file_mode() {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666 & ~mask;
}

}  // namespace

OutputFiles::OutputFiles(std::vector<Request> requests, OnSignal on_signal)
    : requests_(std::move(requests)), on_signal_(on_signal) {
  std::vector<std::pair<std::string, std::string>> files;  // (path, option)
  for (const Request& r : requests_) {
    if (r.path.empty()) continue;
    const Target t = resolve(r);
    if (t.kind != Kind::file) continue;
    for (const auto& [path, option] : files) {
      if (path == t.path) throw InputError(r.option, r.path + " is also the output of " + option);
    }
    files.emplace_back(t.path, r.option);
  }
}

void OutputFiles::write(const std::vector<std::string>& contents) const {
  if (contents.size() != requests_.size()) {
    throw std::logic_error("OutputFiles::write: " + std::to_string(contents.size()) + " contents for " +
                           std::to_string(requests_.size()) + " outputs");
  }
  if (on_signal_ == OnSignal::stop) throw_if_interrupted();  // a signal in the command's last steps
  std::vector<Target> targets(requests_.size());
  for (std::size_t i = 0; i < requests_.size(); ++i) {
    if (requested(i)) targets[i] = resolve(requests_[i]);
  }
  TempFiles temps;
  std::vector<std::pair<int, std::size_t>> staged;  // (temp slot, output)
  // 1. every file to a temporary file next to its target
  for (std::size_t i = 0; i < requests_.size(); ++i) {
    if (!requested(i) || targets[i].kind != Kind::file) continue;
    const Target& t = targets[i];
    const auto [fd, slot] = temps.create(t.path, requests_[i].option);
    staged.emplace_back(slot, i);
    struct Closer {
      int fd;
      ~Closer() {
        if (fd >= 0) ::close(fd);
      }
    } closer{fd};
    write_all(fd, contents[i], requests_[i].option, requests_[i].path, on_signal_);
    ::fchmod(fd, t.exists ? (t.st.st_mode & 07777) : new_file_mode());
    if (t.exists && ::geteuid() == 0) {
      if (::fchown(fd, t.st.st_uid, t.st.st_gid) != 0) { /* keep root's ownership */ }
    }
    if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) {
      throw InputError(requests_[i].option, requests_[i].path + ": write failed: " + errno_text(errno));
    }
    closer.fd = -1;
    if (::close(fd) != 0) {
      throw InputError(requests_[i].option, requests_[i].path + ": write failed: " + errno_text(errno));
    }
  }
  // 2. the streams, written through
  for (std::size_t i = 0; i < requests_.size(); ++i) {
    if (!requested(i) || targets[i].kind == Kind::file) continue;
    if (targets[i].kind == Kind::stdout_stream) {
      std::cout << contents[i];
      std::cout.flush();
      if (!std::cout) throw InputError(requests_[i].option, "cannot write to stdout");
      continue;
    }
    const int fd = open_stream(targets[i], on_signal_);
    if (fd < 0) throw InputError(requests_[i].option, requests_[i].path + ": cannot open: " + errno_text(errno));
    struct Closer {
      int fd;
      ~Closer() { ::close(fd); }
    } closer{fd};
    write_all(fd, contents[i], requests_[i].option, requests_[i].path, on_signal_);
  }
  // 3. every file into place at once
  const SignalsHeld held;
  for (const auto& [slot, i] : staged) {
    if (::rename(temps.path(slot), targets[i].path.c_str()) != 0) {
      throw InputError(requests_[i].option, requests_[i].path + ": cannot move the new file into place: " +
                                               errno_text(errno));
    }
    temps.release(slot);
  }
}

void write_output(const std::string& path, const std::string& content, OnSignal on_signal) {
  OutputFiles({{"output", path}}, on_signal).write({content});
}

}  // namespace cafes
