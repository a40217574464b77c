#pragma once
/// The rig: one line of pretensioned parallel cables between two anchors, with the
/// driven cable loop, the clamp, and the sag model to use (`cafes.rig/1`).
///
/// Frames and units: x along the cable from the left anchor (m), z up (m); the
/// cable is inclined by `incline_rad` (positive = the right anchor is higher).
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cafes/core/limits.hpp"

namespace cafes {

class JsonView;

/// The driven cable loop: upper strand moves +speed, lower strand -speed.
struct Drive {
  double speed_mps = 0.105;            ///< strand speed along the cable, m/s (> 0)
  std::optional<int> max_clamped;      ///< at most this many CAFEs on moving strands at once; nullopt = unlimited
  std::optional<double> roller_radius_m;     ///< when given, speed = radius · angular speed
  std::optional<double> roller_speed_rad_s;  ///< roller angular speed, rad/s
};

/// The toggle clamp: a cam that presses one of three cables (Hertz contact).
struct Clamp {
  double switch_time_s = 0.3;          ///< minimum time between two commands of one CAFE, s
  double engage_delay_s = 0.0;         ///< a command issued at t changes the velocity at t + delay, s
  double cam_radius_m = 0.01;          ///< R_c, cam radius, m
  double pad_modulus_Pa = 2.0e7;       ///< E, Young's modulus of the pad material, Pa
  double pad_deformation_m = 0.0005;   ///< δ, pad compression, m
  double friction = 0.8;               ///< μ between pad and cable
  double accel_time_s = 0.05;          ///< time to reach strand speed after clamp-on (sets m·a), s
  /// The contact above describes a real clamp: check_cafe_load checks its holding force.
  /// rig_from_json sets it when the rig gives any of cam_radius_m, pad_modulus_Pa,
  /// pad_deformation_m or friction; a clamp given only by its timing (benchmark
  /// translations) is not force-checked.
  bool check_holding = false;
};

/// The parallel load-carrying cables; loads are shared by all `count` cables.
struct Cables {
  int count = 6;                                  ///< number of parallel cables
  double pretension_N = 588.6;                    ///< pretension of each cable, N
  std::optional<double> stiffness_N_per_m;        ///< k of each cable (paper model), N/m
  std::optional<double> EA_N;                     ///< axial stiffness of each cable (elastic model), N
  double mass_per_m_kg = 0.0;                     ///< self-weight of each cable, kg/m
  std::optional<double> breaking_load_N;          ///< breaking load of each cable, N
};

enum class SagModel { paper, elastic };

struct Rig {
  std::string name;
  std::string where;                    ///< where it was read ("rig.json: $"), for messages; "" when built in code
  double span_m = 1.5;                  ///< anchor-to-anchor distance along the cable, m
  double incline_rad = 0.0;             ///< cable incline to the horizontal, rad
  double travel_min_m = 0.0;            ///< CAFE centres stay in [travel_min_m, travel_max_m], m
  double travel_max_m = 1.5;
  double min_gap_m = 0.0;               ///< clearance between neighbouring CAFE bodies, m
  std::vector<double> supports_m;       ///< intermediate supports (z pinned), sorted, inside (0, span), m
  Drive drive;
  Clamp clamp;
  Cables cables;
  SagModel sag_model = SagModel::paper;
  double damping_N_s_per_m = 5.0;       ///< vertical damping c per CAFE, N·s/m

  /// k of one cable for the paper model (stiffness_N_per_m, or EA/span).
  double paper_stiffness_N_per_m() const;
  /// EA of one cable for the elastic model (EA_N, or stiffness · span).
  double axial_stiffness_N() const;
};

/// Work limit of every rig (docs/limits.md).
inline constexpr WorkLimit kRigMaxSupports{"rig.supports", 10000, "supports"};

/// Reads and validates a rig object. Every problem throws InputError naming the path.
Rig rig_from_json(const JsonView& view);
/// Loads a rig from a file (or "-").
Rig load_rig_file(const std::string& path);
/// A rig given inline (an object) or by a path relative to the including file.
Rig rig_from_inline_or_path(const JsonView& view, const std::string& including_file);
nlohmann::json rig_to_json(const Rig& rig);

const char* to_string(SagModel model);

}  // namespace cafes
