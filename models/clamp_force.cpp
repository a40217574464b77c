#include "cafes/models/clamp_force.hpp"

#include <cmath>

#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"

namespace cafes {

double hertz_force_N(double modulus_Pa, double cam_radius_m, double deformation_m) {
  CAFES_REQUIRE(modulus_Pa > 0 && cam_radius_m > 0 && deformation_m > 0,
                "E = " << modulus_Pa << " Pa, R_c = " << cam_radius_m << " m, delta = " << deformation_m << " m");
  return 4.0 / 3.0 * modulus_Pa * std::sqrt(cam_radius_m) * std::pow(deformation_m, 1.5);
}

HoldingCheck clamp_holding(const Rig& rig, double mass_kg, double payload_kg) {
  CAFES_REQUIRE(mass_kg > 0 && payload_kg >= 0, "mass_kg = " << mass_kg << ", payload_kg = " << payload_kg);
  HoldingCheck h{};
  h.normal_force_N = hertz_force_N(rig.clamp.pad_modulus_Pa, rig.clamp.cam_radius_m, rig.clamp.pad_deformation_m);
  h.holding_force_N = rig.clamp.friction * h.normal_force_N;
  const double accel = rig.drive.speed_mps / rig.clamp.accel_time_s;
  h.required_force_N = (mass_kg + payload_kg) * (kGravity_mps2 * std::abs(std::sin(rig.incline_rad)) + accel);
  h.margin_N = h.holding_force_N - h.required_force_N;
  h.safety_factor = h.holding_force_N / h.required_force_N;
  return h;
}

HoldingCheck check_cafe_load(const Rig& rig, double mass_kg, double payload_kg, const std::string& mass_where,
                             const std::string& payload_where) {
  if (!(std::isfinite(mass_kg) && mass_kg > 0)) {
    throw InputError(mass_where, "a CAFE mass must be a finite number > 0 kg, got " + fmt(mass_kg));
  }
  if (!(std::isfinite(payload_kg) && payload_kg >= 0)) {
    throw InputError(payload_where, "a payload must be a finite number >= 0 kg, got " + fmt(payload_kg));
  }
  const HoldingCheck h = clamp_holding(rig, mass_kg, payload_kg);
  if (rig.clamp.check_holding && !h.holds()) {
    const std::string clamp = rig.where.empty() ? "the rig's clamp" : "the clamp (" + rig.where + ".clamp)";
    throw InputError(payload_kg > 0 ? payload_where : mass_where, clamp + " cannot hold a CAFE of " + fmt(mass_kg) + " kg" +
                                (payload_kg > 0 ? " with " + fmt(payload_kg) + " kg payload" : std::string()) +
                                ": holding force mu*F_c = " + fmt("%.3g", h.holding_force_N) + " N < required " +
                                fmt("%.3g", h.required_force_N) + " N at clamp-on");
  }
  return h;
}

}  // namespace cafes
