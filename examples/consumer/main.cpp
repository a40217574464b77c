// Uses the installed library the way an application does: the paper's 2.5 mm on the lab
// rig, a plan checked by the independent verifier, and a greenhouse design.
//
//   consumer SHARE_DIR      (SHARE_DIR = <prefix>/share/cafes)
//
// Exits 0 when every result is what the paper and the verifier say, 1 otherwise.
#include <cafes/cafes.hpp>

#include <cmath>
#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer SHARE_DIR\n");
    return 2;
  }
  const std::string share = argv[1];
  try {
    std::printf("cafes %s\n", cafes::version());

    // Static sag: two 1.4 kg CAFEs on the lab rig (paper: 2.5 mm).
    const cafes::Rig rig = cafes::load_rig_file(share + "/rigs/epfl-1.5m.json");
    const cafes::SagResult sag = cafes::solve_sag(rig, {{0.643, 1.4}, {0.857, 1.4}});
    std::printf("sag: %.2f mm\n", sag.max_sag_m * 1000);
    if (!sag.converged || std::abs(sag.max_sag_m * 1000 - 2.5) > 0.05) return 1;

    // Plan + verify.
    const cafes::Scenario sc = cafes::load_scenario_file(share + "/scenarios/mixed-mode-lab.json");
    cafes::PlanOptions po;
    po.time_limit_s = 10;
    const cafes::PlanResult p = cafes::plan(sc, po);
    if (p.status != cafes::PlanStatus::optimal && p.status != cafes::PlanStatus::feasible) return 1;
    const cafes::Schedule schedule = cafes::build_schedule(sc, p);
    const std::vector<cafes::Violation> violations = cafes::verify_schedule(sc, schedule);
    std::printf("plan: makespan %.2f s (%s), %zu violations\n", schedule.makespan_s, schedule.status.c_str(),
                violations.size());
    if (!violations.empty()) return 1;

    // Design.
    const cafes::Greenhouse house = cafes::load_greenhouse_file(share + "/greenhouses/tunnel-4x2.json");
    const cafes::DesignResult d = cafes::design_greenhouse(house);
    std::printf("design: %zu lines, cost %.0f, %s\n", d.lines.size(), d.cost, d.feasible ? "feasible" : "infeasible");
    if (!d.feasible) return 1;
  } catch (const cafes::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
