// The dynamics model: validation, derived constants, restart times and clamp events.
#include "cafes/models/dynamics.hpp"

#include <algorithm>
#include <cmath>

#include "cafes/core/error.hpp"
#include "cafes/models/detail/dynamics_forces.hpp"
#include "cafes/models/clamp_force.hpp"

namespace cafes {

double nominal_position_m(const DynamicsModel& model, int cafe, double t_s) {
  return position_at(model.cafes.at(cafe).trajectory, t_s);
}

double cafe_mass_kg(const DynamicsModel& model, int cafe, double t_s) {
  const CafeMotion& c = model.cafes.at(cafe);
  double m = c.mass_kg;
  for (const PayloadInterval& p : c.payloads) {
    if (t_s >= p.start_s && t_s < p.end_s) m += p.mass_kg;
  }
  return m;
}

const char* to_string(Integrator integrator) {
  switch (integrator) {
    case Integrator::automatic: return "automatic";
    case Integrator::dormand_prince: return "dormand-prince";
    case Integrator::rosenbrock: return "rosenbrock";
  }
  return "?";
}

DynamicsModel make_dynamics_model(const Rig& rig, std::vector<CafeMotion> cafes, const DynamicsOptions& options) {
  DynamicsModel m;
  m.rig = rig;
  m.options = options;
  const double S = rig.span_m;
  CAFES_REQUIRE(S > 0, "span_m = " << S);
  CAFES_REQUIRE(options.cable_nodes >= 0 && options.cable_nodes <= 1000, "cable_nodes = " << options.cable_nodes);
  CAFES_REQUIRE(options.abs_tol > 0 && options.rel_tol >= 0, "tolerances " << options.abs_tol << ", " << options.rel_tol);
  CAFES_REQUIRE(options.drive_damping_ratio >= 0, "drive_damping_ratio = " << options.drive_damping_ratio);
  CAFES_REQUIRE(options.cable_strain_damping_s >= 0, "cable_strain_damping_s = " << options.cable_strain_damping_s);
  m.damping_N_s_per_m = options.damping_N_s_per_m.value_or(rig.damping_N_s_per_m);
  CAFES_REQUIRE(m.damping_N_s_per_m >= 0, "damping = " << m.damping_N_s_per_m);
  const double mu = options.cable_mass_per_m_kg.value_or(rig.cables.mass_per_m_kg);
  CAFES_REQUIRE(mu >= 0, "cable mass per m = " << mu);
  if (options.cable_nodes > 0) {
    CAFES_REQUIRE(mu > 0, "lumped cable nodes need a cable mass per metre > 0");
  }
  m.self_weight = mu > 0 && (options.cable_nodes > 0 || rig.sag_model == SagModel::elastic);
  m.cable_mass_per_m_kg = m.self_weight ? mu : 0.0;
  m.gravity_normal_mps2 = kGravity_mps2 * std::cos(rig.incline_rad);
  m.gravity_along_mps2 = kGravity_mps2 * std::sin(rig.incline_rad);
  CAFES_REQUIRE(!(options.integrator == Integrator::rosenbrock && options.drive_compliance),
                "the Rosenbrock integrator does not model drive compliance");
  m.implicit = options.integrator == Integrator::rosenbrock;
  m.drive_EA_N = options.drive_EA_N.value_or(rig.axial_stiffness_N());
  CAFES_REQUIRE(m.drive_EA_N > 0, "drive EA = " << m.drive_EA_N);

  std::vector<double> bp;
  for (std::size_t i = 0; i < cafes.size(); ++i) {
    const CafeMotion& c = cafes[i];
    CAFES_REQUIRE(c.mass_kg > 0, "CAFE " << c.id << " mass " << c.mass_kg);
    CAFES_REQUIRE(!c.trajectory.empty(), "CAFE " << c.id << " has no trajectory");
    for (std::size_t k = 0; k < c.trajectory.size(); ++k) {
      const Knot& kn = c.trajectory[k];
      CAFES_REQUIRE(std::isfinite(kn.t_s) && kn.t_s >= 0, "CAFE " << c.id << " knot time " << kn.t_s);
      CAFES_REQUIRE(kn.position_m > 0 && kn.position_m < S,
                    "CAFE " << c.id << " knot position " << kn.position_m << " outside (0, " << S << ")");
      if (k > 0) {
        const Knot& pk = c.trajectory[k - 1];
        CAFES_REQUIRE(kn.t_s >= pk.t_s, "CAFE " << c.id << " knots not sorted at " << kn.t_s);
        CAFES_REQUIRE(kn.t_s > pk.t_s || std::abs(kn.position_m - pk.position_m) < 1e-9,
                      "CAFE " << c.id << " trajectory jumps at t = " << kn.t_s);
      }
      bp.push_back(kn.t_s);
    }
    for (const PayloadInterval& p : c.payloads) {
      CAFES_REQUIRE(p.mass_kg >= 0 && p.end_s >= p.start_s && p.start_s >= 0,
                    "CAFE " << c.id << " payload " << p.mass_kg << " kg over [" << p.start_s << ", " << p.end_s << "]");
      bp.push_back(p.start_s);
      bp.push_back(p.end_s);
    }
    if (i > 0) {
      CAFES_REQUIRE(c.trajectory.front().position_m > cafes[i - 1].trajectory.front().position_m,
                    "CAFEs not sorted left to right at " << c.id);
    }
  }
  std::sort(bp.begin(), bp.end());
  for (double t : bp) {
    if (t <= 1e-12) continue;
    if (m.breakpoints_s.empty() || t - m.breakpoints_s.back() > 1e-9) m.breakpoints_s.push_back(t);
  }
  m.last_motion_s = m.breakpoints_s.empty() ? 0.0 : m.breakpoints_s.back();

  // Clamp events: every change of the trajectory's slope.
  const double vtol = 1e-9;
  for (std::size_t i = 0; i < cafes.size(); ++i) {
    const auto& kn = cafes[i].trajectory;
    double prev = 0;
    for (std::size_t k = 0; k < kn.size(); ++k) {
      double next = 0;
      // slope of the first non-degenerate segment starting at knot k
      std::size_t j = k + 1;
      while (j < kn.size() && kn[j].t_s <= kn[k].t_s) ++j;
      if (j < kn.size()) next = (kn[j].position_m - kn[k].position_m) / (kn[j].t_s - kn[k].t_s);
      if (k + 1 < kn.size() && kn[k + 1].t_s <= kn[k].t_s) continue;  // degenerate knot
      if (std::abs(next - prev) > vtol) {
        ClampEvent e;
        e.t_s = kn[k].t_s;
        e.cafe = static_cast<int>(i);
        e.clamp = next > vtol ? ClampState::upper : next < -vtol ? ClampState::lower : ClampState::stationary;
        m.events.push_back(e);
      }
      prev = next;
    }
  }
  std::stable_sort(m.events.begin(), m.events.end(), [](const ClampEvent& a, const ClampEvent& b) {
    return a.t_s < b.t_s || (a.t_s == b.t_s && a.cafe < b.cafe);
  });
  m.cafes = std::move(cafes);
  return m;
}

}  // namespace cafes
