// User errors are exit 2 with a readable message; exit 3 is for internal errors only.
#include <catch2/catch.hpp>

#include <unistd.h>

#include "tests/support/cli_util.hpp"

using namespace cafes::test;

TEST_CASE("missing, directory and binary inputs are exit 2 naming the file", "[exit][cli]") {
  const std::string dir = temp_dir();
  const std::string rig = source_path("data/rigs/epfl-1.5m.json");
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::string scenario = source_path("data/scenarios/mixed-mode-lab.json");
  for (const Case& c : {
           Case{{"sag", dir + "/none.json", "--at", "0.5"}, dir + "/none.json: cannot open for reading: no such file"},
           Case{{"sag", dir, "--at", "0.5"}, dir + ": is a directory, not a JSON file"},
           Case{{"scale", "/dev/zero"}, "/dev/zero: not valid JSON: byte 1 is a NUL character"},
           Case{{"plan", dir}, dir + ": is a directory, not a JSON file"},
           Case{{"verify", scenario, dir}, dir + ": is a directory, not a JSON file"},
           Case{{"simulate", scenario, dir + "/none.json"}, dir + "/none.json: cannot open for reading: no such file"},
           Case{{"design", dir}, dir + ": is a directory, not a JSON file"},
           Case{{"sag", rig, "--loads", dir}, dir + ": is a directory, not a JSON file"},
       }) {
    INFO(c.args[0] << " " << c.args[1]);
    const auto r = run_cafes(c.args);
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("error: " + c.message) != std::string::npos);
    CHECK(r.err.find("internal error") == std::string::npos);
  }
}

TEST_CASE("an unreadable input is exit 2", "[exit][cli]") {
  if (::geteuid() == 0) return;  // root reads anything
  const std::string dir = temp_dir(), path = dir + "/rig.json";
  write_file(path, read_file(source_path("data/rigs/epfl-1.5m.json")));
  std::filesystem::permissions(path, std::filesystem::perms::none);
  const auto r = run_cafes({"sag", path, "--at", "0.5"});
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("permission denied") != std::string::npos);
}

TEST_CASE("a misspelt subcommand or option gets a suggestion, exit 2", "[exit][cli]") {
  const auto plann = run_cafes({"plann", "x.json"});
  CHECK(plann.exit_code == 2);
  CHECK(plann.err.find("error: unknown command 'plann'; did you mean 'plan'?") != std::string::npos);
  const auto unknown = run_cafes({"frobnicate"});
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.err.find("error: unknown command 'frobnicate'\ncommands: sag scale plan verify simulate design") !=
        std::string::npos);
  const auto att = run_cafes({"sag", source_path("data/rigs/epfl-1.5m.json"), "--att", "0.5"});
  CHECK(att.exit_code == 2);
  CHECK(att.err.find("unknown option '--att'; did you mean '--at'?") != std::string::npos);
}

TEST_CASE("an option out of range names a readable range", "[exit][cli]") {
  const std::string scenario = source_path("data/scenarios/mixed-mode-lab.json");
  for (const std::vector<std::string>& args : {std::vector<std::string>{"plan", scenario, "--time-limit", "-1"},
                                               std::vector<std::string>{"plan", scenario, "--time-limit", "1e999"},
                                               std::vector<std::string>{"plan", scenario, "--stagger", "-2"}}) {
    INFO(args[2] << " " << args[3]);
    const auto r = run_cafes(args);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(args[2] + ": must be a finite number ") != std::string::npos);
    CHECK(r.err.size() < 200);
  }
}
