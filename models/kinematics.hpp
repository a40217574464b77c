#pragma once
/// Clamp kinematics and timing (paper eq. 1–2).
///
/// A CAFE clamps one of three cables: the lower strand (velocity −v), the stationary
/// cable (0) or the upper strand (+v), v = r·ω along the cable. A command issued at
/// t changes the velocity at t + engage_delay; commands of one CAFE are at least
/// switch_time apart; the cam order is lower–stationary–upper, so a reversal passes
/// through `stationary` (two commands).
#include <optional>
#include <string>
#include <utility>
#include <cstddef>
#include <vector>

namespace cafes {

enum class ClampState { lower, stationary, upper };

/// −1, 0, +1 for lower, stationary, upper.
int direction(ClampState state);
const char* to_string(ClampState state);
/// Parses "lower" | "stationary" | "upper".
std::optional<ClampState> clamp_state_from_string(const std::string& name);
/// True when the cam can go from `from` to `to` in one command (adjacent states).
bool is_adjacent(ClampState from, ClampState to);

/// One command to one CAFE's clamp.
struct ClampCommand {
  double t_s;        ///< issue time, s
  ClampState clamp;  ///< state to switch to
};

/// A knot of a piecewise-linear trajectory, position along the cable.
struct Knot {
  double t_s;
  double position_m;
};

struct ClampTiming {
  double speed_mps;        ///< strand speed v, m/s (> 0)
  double switch_time_s;    ///< min time between commands, s
  double engage_delay_s;   ///< command-to-effect delay, s
};

/// Strand speed from roller radius (m) and angular speed (rad/s): v = r·ω.
double strand_speed_mps(double roller_radius_m, double roller_speed_rad_s);

/// Position along the cable → (x, z) in the anchor frame for an incline (paper eq. 1).
std::pair<double, double> along_cable_to_xz(double s_m, double incline_rad);

/// The nominal trajectory of a CAFE starting at `x0_m`, stationary, under `commands`
/// (sorted by time): knots at t = 0 and at every effect time, and a final knot at
/// `t_end_s` (if later). Throws std::invalid_argument on unsorted commands.
std::vector<Knot> trajectory_from_commands(double x0_m, const std::vector<ClampCommand>& commands,
                                           const ClampTiming& timing, double t_end_s);

/// Position at time t of a piecewise-linear trajectory (constant before the first
/// knot and after the last).
double position_at(const std::vector<Knot>& knots, double t_s);

/// position_at() for times that never decrease: walks on from the knot it found last, so a
/// sweep over a trajectory costs O(knots + calls); the same two knots, the same value.
class PositionCursor {
 public:
  explicit PositionCursor(const std::vector<Knot>& knots) : k_(&knots) {}
  double operator()(double t_s);

 private:
  const std::vector<Knot>* k_;
  std::size_t hi_ = 0;  ///< the first knot after the last time asked (0: not placed yet)
};

/// Problems with a command list by the timing rules (empty = fine): commands closer
/// than switch_time, non-adjacent cam moves, commands before `earliest_s`, repeats.
std::vector<std::string> command_rule_violations(const std::vector<ClampCommand>& commands,
                                                 const ClampTiming& timing, double earliest_s);

}  // namespace cafes
