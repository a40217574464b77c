// Output that is safe to point anywhere: symlinks, devices, FIFOs, read-only files,
// several files together or not at all, no temporary file left behind (signals too),
// and no non-finite number written.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "cafes/core/error.hpp"
#include "cafes/core/output.hpp"
#include "tests/support/cli_util.hpp"

extern char** environ;

using namespace cafes::test;
namespace fs = std::filesystem;

namespace {

const std::string& lab_rig() {
  static const std::string path = source_path("data/rigs/epfl-1.5m.json");
  return path;
}

std::vector<std::string> files_in(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("output through a symlink writes its target and leaves the link", "[output][cli]") {
  const std::string dir = temp_dir();
  write_file(dir + "/target.json", "old");
  fs::create_symlink("target.json", dir + "/link.json");
  const auto r = run_cafes({"sag", lab_rig(), "--at", "0.5", "-o", dir + "/link.json"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(fs::is_symlink(dir + "/link.json"));
  CHECK(nlohmann::json::parse(read_file(dir + "/target.json"))["format"] == "cafes.sag/2");
  CHECK(files_in(dir) == std::vector<std::string>{"link.json", "target.json"});
  // a dangling link: the target is created where it points
  fs::create_symlink("new.json", dir + "/dangling.json");
  REQUIRE(run_cafes({"sag", lab_rig(), "--at", "0.5", "-o", dir + "/dangling.json"}).exit_code == 0);
  CHECK(fs::is_symlink(dir + "/dangling.json"));
  CHECK(fs::is_regular_file(dir + "/new.json"));
}

TEST_CASE("output to a character device writes through and leaves the device", "[output][cli]") {
  const std::string dir = temp_dir();
  std::string device = "/dev/null";
  if (::geteuid() == 0) {
    // As root, a private node of the null device, so that a broken build cannot replace /dev/null.
    device = dir + "/null";
    REQUIRE(::mknod(device.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0);
  }
  const auto r = run_cafes({"scale", lab_rig(), "--spans", "2", "--cafes", "1", "-o", device, "--svg", device});
  INFO(r.err);
  CHECK(r.exit_code == 0);
  struct stat st {};
  REQUIRE(::stat(device.c_str(), &st) == 0);
  CHECK(S_ISCHR(st.st_mode));
  if (device != "/dev/null") CHECK(files_in(dir) == std::vector<std::string>{"null"});
}

TEST_CASE("output to a FIFO writes through to its reader", "[output][cli]") {
  const std::string dir = temp_dir(), fifo = dir + "/pipe";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  std::string received;
  std::thread reader([&] {
    std::ifstream in(fifo);
    received.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  });
  const auto r = run_cafes({"sag", lab_rig(), "--at", "0.5", "-o", fifo});
  reader.join();
  CHECK(r.exit_code == 0);
  CHECK(nlohmann::json::parse(received)["format"] == "cafes.sag/2");
  struct stat st {};
  REQUIRE(::stat(fifo.c_str(), &st) == 0);
  CHECK(S_ISFIFO(st.st_mode));
}

TEST_CASE("a file without write permission is refused and left as it is, also for root", "[output][cli]") {
  const std::string dir = temp_dir(), out = dir + "/out.json";
  write_file(out, "keep me");
  fs::permissions(out, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  const auto r = run_cafes({"sag", lab_rig(), "--at", "0.5", "-o", out});
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("error: -o: " + out + ": the file is not writable (permission denied); it is left as it is") !=
        std::string::npos);
  CHECK(read_file(out) == "keep me");
}

TEST_CASE("a replaced file keeps its permission bits", "[output][cli]") {
  const std::string dir = temp_dir(), out = dir + "/out.json";
  write_file(out, "old");
  fs::permissions(out, fs::perms::owner_read | fs::perms::owner_write);
  REQUIRE(run_cafes({"sag", lab_rig(), "--at", "0.5", "-o", out}).exit_code == 0);
  CHECK(fs::status(out).permissions() == (fs::perms::owner_read | fs::perms::owner_write));
  CHECK(read_file(out) != "old");
}

TEST_CASE("outputs that cannot be written are refused before any work, exit 2", "[output][cli]") {
  const std::string dir = temp_dir();
  struct Case {
    std::string path, message;
  };
  for (const Case& c : {Case{dir, "error: -o: " + dir + " is a directory; give a file name"},
                        Case{dir + "/no/such/dir/out.json", "the directory " + dir + "/no/such/dir does not exist"},
                        Case{"/dev/null/out.json", "/dev/null is not a directory"}}) {
    INFO(c.path);
    const auto r = run_cafes({"sag", lab_rig(), "--at", "0.5", "-o", c.path});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(c.message) != std::string::npos);
  }
  // the same file twice
  const auto twice = run_cafes({"scale", lab_rig(), "-o", dir + "/a", "--svg", dir + "/a"});
  CHECK(twice.exit_code == 2);
  CHECK(twice.err.find("--svg: " + dir + "/a is also the output of -o") != std::string::npos);
}

TEST_CASE("a failed run leaves every existing output as it was, several outputs appear together", "[output][cli]") {
  const std::string dir = temp_dir(), json = dir + "/scale.json", svg = dir + "/scale.svg";
  write_file(json, "old json");
  write_file(svg, "old svg");
  // the SVG is refused before the work starts: neither file changes
  fs::permissions(svg, fs::perms::owner_read);
  auto r = run_cafes({"scale", lab_rig(), "-o", json, "--svg", svg});
  CHECK(r.exit_code == 2);
  CHECK(read_file(json) == "old json");
  fs::permissions(svg, fs::perms::owner_read | fs::perms::owner_write);
  // bad input: nothing changes
  r = run_cafes({"scale", lab_rig(), "-o", json, "--svg", svg, "--spans", "-1"});
  CHECK(r.exit_code == 2);
  CHECK(read_file(json) == "old json");
  CHECK(read_file(svg) == "old svg");
  // success: both replaced, no temporary file left
  r = run_cafes({"scale", lab_rig(), "-o", json, "--svg", svg, "--spans", "2,5", "--cafes", "1"});
  CHECK(r.exit_code == 0);
  CHECK(read_file(json).find("cafes.scale/2") != std::string::npos);
  CHECK(read_file(svg).find("<svg") != std::string::npos);
  CHECK(files_in(dir) == std::vector<std::string>{"scale.json", "scale.svg"});
}

TEST_CASE("a signal while the outputs are written leaves no temporary file and no new file", "[output][cli]") {
  // -o goes to a FIFO nobody reads: the process waits there, with the SVG staged in a
  // temporary file, until the signal ends it: SIGTERM and SIGINT through the interruption
  // handler (exit 130, nothing written), SIGHUP and SIGQUIT at their default action.
  for (int sig : {SIGTERM, SIGINT, SIGHUP, SIGQUIT}) {
    INFO(sig);
    const std::string dir = temp_dir(), fifo = dir + "/pipe", svg = dir + "/out.svg";
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    std::vector<std::string> args{CAFES_EXE, "scale", lab_rig(), "--spans", "2", "--cafes", "1", "-o", fifo, "--svg", svg};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid;
    REQUIRE(posix_spawn(&pid, CAFES_EXE, &fa, nullptr, argv.data(), environ) == 0);
    posix_spawn_file_actions_destroy(&fa);
    bool staged = false;
    for (int i = 0; i < 3000 && !staged; ++i) {  // up to 30 s (sanitizer builds start slowly)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      staged = files_in(dir).size() == 2;  // the FIFO and the temporary SVG
    }
    CHECK(staged);
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (sig == SIGTERM || sig == SIGINT) {
      CHECK((WIFEXITED(status) && WEXITSTATUS(status) == 130));
    } else {
      CHECK((WIFSIGNALED(status) && WTERMSIG(status) == sig));
    }
    CHECK(files_in(dir) == std::vector<std::string>{"pipe"});
  }
}

TEST_CASE("json_text refuses a non-finite number with its path", "[output]") {
  nlohmann::json j = {{"a", {{"b", {1.0, std::nan("")}}}}};
  try {
    cafes::json_text(j);
    FAIL("no exception");
  } catch (const std::logic_error& e) {
    CHECK(std::string(e.what()).rfind("output $.a.b[1] is not a finite number", 0) == 0);
  }
  j["a"]["b"][1] = 2.0;
  CHECK(cafes::json_text(j, -1) == "{\"a\":{\"b\":[1.0,2.0]}}\n");
}
