#pragma once
// Reads a Meisel–Bierwirth QCSP instance (.txt) as a Scenario with the translation of
// data/benchmarks/qcsp/README.md (the same as its to_scenario.py). Header-only: used
// by bench_qcsp and by the tests.
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cafes/planner/motion/scenario.hpp"

namespace cafes::qcsp {

struct Instance {
  int n = 0, bays = 0, cranes = 0, travel = 1, safety = 0;
  std::vector<int> p, bay, ready, start;
  std::vector<std::pair<int, int>> phi;  // 0-based (i before j)
};

inline std::vector<int> ints(const std::string& line) {
  std::vector<int> v;
  std::stringstream ss(line);
  std::string tok;
  while (std::getline(ss, tok, ',')) v.push_back(std::stoi(tok));
  return v;
}

inline Instance read_instance(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    while (!l.empty() && (l.back() == '\r' || l.back() == ' ')) l.pop_back();
    if (!l.empty()) lines.push_back(l);
  }
  Instance I;
  const auto h = ints(lines.at(0));
  I.n = h.at(0), I.bays = h.at(1), I.cranes = h.at(4), I.travel = h.at(5), I.safety = h.at(6);
  I.p = ints(lines.at(1));
  I.bay = ints(lines.at(2));
  I.ready = ints(lines.at(3));
  I.start = ints(lines.at(4));
  std::size_t i = 5;
  while (lines.at(i) != "Phi:") ++i;
  for (++i; lines.at(i) != "Psi:"; ++i) {
    const auto pr = ints(lines[i]);
    I.phi.push_back({pr.at(0) - 1, pr.at(1) - 1});
  }
  return I;
}

inline Scenario to_scenario(const Instance& I, const std::string& name) {
  Scenario s;
  s.name = name;
  s.rig.name = "qcsp-" + std::to_string(I.bays) + "-bays";
  s.rig.span_m = I.bays + 1;
  s.rig.travel_min_m = 1;
  s.rig.travel_max_m = I.bays;
  s.rig.min_gap_m = I.safety + 1;
  s.rig.drive.speed_mps = 1.0 / I.travel;
  s.rig.drive.max_clamped.reset();
  s.rig.clamp.switch_time_s = 0;
  s.rig.clamp.engage_delay_s = 0;
  for (int k = 0; k < I.cranes; ++k) {
    CafeSpec c;
    c.id = "c" + std::to_string(k + 1);
    c.position_m = I.start[k];
    c.length_m = 0;
    c.zone_min_m = 1;
    c.zone_max_m = I.bays;
    c.ready_s = I.ready[k];
    s.cafes.push_back(c);
  }
  for (int j = 0; j < I.n; ++j) {
    TaskSpec t;
    t.id = "t" + std::to_string(j + 1);
    t.position_m = I.bay[j];
    t.duration_s = I.p[j];
    s.tasks.push_back(t);
  }
  for (auto [a, b] : I.phi) s.tasks[b].after.push_back(a);
  return s;
}

/// The instance as a `cafes.scenario/1` document, field for field what to_scenario.py writes.
inline nlohmann::json to_scenario_json(const Instance& I, const std::string& name) {
  using nlohmann::json;
  json rig = {{"format", "cafes.rig/1"},
              {"name", "qcsp-" + std::to_string(I.bays) + "-bays"},
              {"span_m", I.bays + 1},
              {"incline_deg", 0},
              {"travel_m", {1, I.bays}},
              {"min_gap_m", I.safety + 1},
              {"supports_m", json::array()},
              {"drive", {{"speed_mps", 1.0 / I.travel}, {"max_clamped", nullptr}}},
              {"clamp", {{"switch_time_s", 0.0}, {"engage_delay_s", 0.0}}},
              {"cables", {{"count", 6}, {"pretension_N", 588.6}, {"stiffness_N_per_m", 18148.5}, {"mass_per_m_kg", 0.0}}},
              {"sag_model", "paper"}};
  json cafes = json::array();
  for (int k = 0; k < I.cranes; ++k)
    cafes.push_back({{"id", "c" + std::to_string(k + 1)},
                     {"position_m", I.start[k]},
                     {"mass_kg", 1.4},
                     {"length_m", 0.0},
                     {"ready_s", I.ready[k]}});
  std::vector<std::vector<std::string>> after(I.n);
  for (auto [a, b] : I.phi) after[b].push_back("t" + std::to_string(a + 1));
  json tasks = json::array();
  for (int j = 0; j < I.n; ++j) {
    json t = {{"id", "t" + std::to_string(j + 1)}, {"position_m", I.bay[j]}, {"duration_s", I.p[j]}};
    if (!after[j].empty()) t["after"] = after[j];
    tasks.push_back(t);
  }
  return {{"format", "cafes.scenario/1"}, {"name", name}, {"rig", rig}, {"cafes", cafes}, {"tasks", tasks},
          {"options", {{"time_limit_s", 2}, {"seed", 1}}}};
}

}  // namespace cafes::qcsp
