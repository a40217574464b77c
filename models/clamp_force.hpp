#pragma once
/// Clamp holding force: Hertz contact of the cam on the pad, F_c = 4/3·E·√R_c·δ^{3/2},
/// holding force μ·F_c, against what the CAFE needs on the cable.
#include <string>

#include "cafes/models/rig.hpp"

namespace cafes {

/// Hertz normal force, N. E in Pa, R_c in m, δ in m (all > 0).
double hertz_force_N(double modulus_Pa, double cam_radius_m, double deformation_m);

struct HoldingCheck {
  double normal_force_N;     ///< F_c
  double holding_force_N;    ///< μ·F_c
  double required_force_N;   ///< (m + payload)·(g·|sin θ| + a), a = v / accel_time
  double margin_N;           ///< holding − required
  double safety_factor;      ///< holding / required
  bool holds() const { return margin_N >= 0; }
};

/// The force the clamp must transmit along the cable for a CAFE of `mass_kg` with
/// `payload_kg`, on `rig`'s incline, when it clamps onto a moving strand.
HoldingCheck clamp_holding(const Rig& rig, double mass_kg, double payload_kg = 0.0);

/// The physical checks every command makes on a CAFE it loads the line with (sag, plan,
/// verify, simulate, design): a finite mass > 0, a finite payload >= 0 and — when the
/// rig's clamp is checked (Clamp::check_holding) — a clamp that holds mass + payload when
/// it clamps onto a moving strand (clamp_holding). Throws InputError naming the value at
/// fault (`mass_where` / `payload_where`: its option or JSON path; a clamp that cannot hold
/// is the payload's fault when there is one), its value and the rig's clamp.
HoldingCheck check_cafe_load(const Rig& rig, double mass_kg, double payload_kg, const std::string& mass_where,
                             const std::string& payload_where);

inline constexpr double kGravity_mps2 = 9.81;

}  // namespace cafes
