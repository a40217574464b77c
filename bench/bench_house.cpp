// Benchmark: `cafes plan-house` on a 100 m x 40 m house with 20 lines and 10,000 tasks
// (target: <= 20 s wall on 2 cores; --jobs 2 at least 1.6x faster than --jobs 1).
//
//   build/bench_house [--tasks N] [--runs R] [--keep DIR]
//
// The house: twenty 1.2 m beds 2 m apart along a 100 m house, posts every 5 m, designed by
// the library (`design_greenhouse`, throughput by the planner included); the day: N tasks
// drawn uniformly over the beds, within 0.55 m of the bed's centre line (SplitMix64, seed 1),
// a tenth cooperative pairs at 0.3 m, a twentieth with a release in the first hour and a due
// time four hours later, 15-45 s each (pairs 30-60 s).
// Each run plans the day with `cafes plan-house --jobs 1` and `--jobs 2` (the executable, as
// a user runs it) and checks that both write the same document with every line verified.
// Wall time and the children's CPU time are measured per run; the load average is printed
// before and after, because on a shared machine the speed-up needs two free cores.
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/core/splitmix64.hpp"
#include "cafes/planner/design/design.hpp"
#include "cafes/planner/design/greenhouse.hpp"
#include "cafes/planner/design/report.hpp"
#include "bench/bench_args.hpp"

namespace {

using nlohmann::json;

constexpr int kLines = 20;

json greenhouse() {
  std::ifstream in(CAFES_SOURCE_DIR "/data/greenhouses/venlo-50x12.json");
  json g = json::parse(in);
  g["name"] = "bench-100x40";
  g["length_m"] = 100;
  g["width_m"] = 40;
  g["beds"] = json::array();
  for (int k = 0; k < kLines; ++k) {
    const double y = 1 + 2.0 * k;
    g["beds"].push_back({{"id", "bed-" + std::to_string(k + 1)},
                         {"polygon_m", {{1, y - 0.6}, {99, y - 0.6}, {99, y + 0.6}, {1, y + 0.6}}}});
  }
  g["obstacles"] = json::array();
  g["posts_x_m"] = json::array();
  for (int x = 0; x <= 100; x += 5) g["posts_x_m"].push_back(x);
  g["work"] = {{"tasks_per_m2_per_day", 10}, {"task_duration_s", 30}, {"shift_s", 28800}};
  return g;
}

json day(int n) {
  cafes::SplitMix64 rng{1};
  json tasks = json::array();
  for (int k = 0; k < n; ++k) {
    const int bed = rng.below(kLines);
    json t = {{"id", "t" + std::to_string(k + 1)},
              {"x_m", rng.uniform(1, 99)},
              {"y_m", 1 + 2.0 * bed + rng.uniform(-0.55, 0.55)}};  // both arms of a pair reach it
    const double kind = rng.uniform(0, 1);
    if (kind < 0.10) {
      t["duration_s"] = rng.in(30, 60);
      t["crew"] = 2;
      t["separation_m"] = 0.3;
    } else {
      t["duration_s"] = rng.in(15, 45);
    }
    if (kind >= 0.10 && kind < 0.15) {
      t["release_s"] = rng.in(0, 3600);
      t["due_s"] = t["release_s"].get<int>() + t["duration_s"].get<int>() + 4 * 3600;
    }
    tasks.push_back(t);
  }
  return tasks;
}

void write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

double children_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Run {
  double wall_s = 0, cpu_s = 0;
  int exit_code = 0;
};

Run plan_house(const std::string& dir, int jobs) {
  const std::string out = dir + "/out-" + std::to_string(jobs) + ".json";
  const std::string cmd = std::string("'") + CAFES_EXE + "' plan-house '" + dir + "/day.json' --quiet --jobs " +
                          std::to_string(jobs) + " -o '" + out + "'";
  const double c0 = children_cpu_s();
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  Run r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_s = children_cpu_s() - c0;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int tasks = 10000, runs = 3;
  std::string dir;
  CLI::App app{"times `cafes plan-house` on a generated day"};
  app.add_option("--tasks", tasks, "tasks (default 10000)")->check(CLI::Range(1, 10000000));
  app.add_option("--runs", runs, "runs (default 3)")->check(CLI::Range(1, 1000));
  app.add_option("--keep", dir, "keep the documents in DIR");
  if (const auto rc = cafes::bench::parse_args(app, argc, argv)) return *rc;
  if (dir.empty()) {
    char tmpl[] = "/tmp/bench_house.XXXXXX";
    dir = mkdtemp(tmpl);
  } else {
    std::filesystem::create_directories(dir);
  }
  const json g = greenhouse();
  const auto t0 = std::chrono::steady_clock::now();
  const cafes::Greenhouse gh = cafes::greenhouse_from_json(cafes::JsonView(g, "bench"));
  const cafes::DesignResult d = cafes::design_greenhouse(gh);
  const double design_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!d.feasible || d.lines.size() != kLines) {
    std::printf("the bench house designs to %zu lines (%s), expected %d\n", d.lines.size(),
                d.feasible ? "feasible" : d.reason.c_str(), kLines);
    return 1;
  }
  int cafes = 0;
  for (const auto& l : d.lines) cafes += l.cafes;
  write(dir + "/greenhouse.json", g.dump());
  write(dir + "/design.json", cafes::design_to_json(gh, d).dump());
  write(dir + "/day.json", json{{"format", "cafes.house-tasks/1"},
                                {"name", "bench-day"},
                                {"greenhouse", "greenhouse.json"},
                                {"design", "design.json"},
                                {"tasks", day(tasks)},
                                {"options", {{"time_limit_s", 60}, {"seed", 1}}}}
                               .dump());
  std::printf("house 100 m x 40 m: %d lines, %d CAFEs (designed in %.1f s); %d tasks; files in %s\n", kLines, cafes,
              design_s, tasks, dir.c_str());
  std::printf("load average before: %s\n", load_average().c_str());
  std::vector<double> wall1, wall2, cpu1, cpu2;
  bool same = true;
  for (int r = 0; r < runs; ++r) {
    const Run one = plan_house(dir, 1);
    const Run two = plan_house(dir, 2);
    if (one.exit_code != 0 || two.exit_code != 0) {
      std::printf("plan-house exited %d (--jobs 1) and %d (--jobs 2): not every task was planned\n", one.exit_code,
                  two.exit_code);
      return 1;
    }
    same = same && read(dir + "/out-1.json") == read(dir + "/out-2.json");
    wall1.push_back(one.wall_s), cpu1.push_back(one.cpu_s);
    wall2.push_back(two.wall_s), cpu2.push_back(two.cpu_s);
    std::printf("  run %d: --jobs 1 %.2f s wall (%.2f s CPU), --jobs 2 %.2f s wall (%.2f s CPU)\n", r + 1, one.wall_s,
                one.cpu_s, two.wall_s, two.cpu_s);
  }
  std::printf("load average after: %s\n", load_average().c_str());
  const json out = json::parse(read(dir + "/out-2.json"));
  std::printf("house makespan %.1f s, %d tasks planned, status %s; --jobs 1 and 2 documents %s\n",
              out["makespan_s"].get<double>(), out["tasks"]["planned"].get<int>(),
              out["status"].get<std::string>().c_str(), same ? "identical" : "DIFFER");
  const double w1 = median(wall1), w2 = median(wall2);
  std::printf("median wall: --jobs 1 %.2f s, --jobs 2 %.2f s (target <= 20 s): %s; speed-up %.2fx (target >= 1.6x): %s\n",
              w1, w2, w2 <= 20 ? "PASS" : "FAIL", w1 / w2, w1 / w2 >= 1.6 ? "PASS" : "FAIL");
  std::printf("median CPU: --jobs 1 %.2f s, --jobs 2 %.2f s\n", median(cpu1), median(cpu2));
  return same && w2 <= 20 && w1 / w2 >= 1.6 ? 0 : 1;
}
