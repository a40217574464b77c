#pragma once
/// The executive's estimate of the rig's clock (docs/control.md, "Time base").
///
/// The rig stamps its telemetry with its own clock, which runs at `time_scale` rig seconds
/// per wall second. A message stamped t_s that arrives at wall time w was sent no later
/// than w, so t_s − scale·w ≤ the clock offset, with equality for an instant delivery: the
/// largest t_s − scale·w seen (the fastest delivery) bounds the rig's clock from below
/// without reading a stale message as the present. The bound forgets at `drift` (rig s per
/// rig s) so a rig clock that runs a little slow against the local one is followed.
///
/// `jitter_s` is how far behind the estimate the recent messages arrived (rig s, decaying
/// maximum): the link's delivery jitter plus the rig's own lag (reported, not a margin).
/// `command_lateness_s` is how late the recent commands reached the rig (from its
/// `late-command` faults, decaying maximum): the margin a command needs on its way.
#include <algorithm>
#include <cmath>
#include <limits>

namespace cafes::control {

class RigClock {
 public:
  explicit RigClock(double time_scale = 1, double drift = 1e-4, double half_life_s = 30)
      : scale_(time_scale), drift_(drift), half_life_s_(half_life_s) {}

  /// A message stamped `t_s` (rig time) arrived at `wall_s` (local monotonic seconds).
  void observe(double t_s, double wall_s) {
    forget(wall_s);
    offset_ = std::max(offset_, t_s - scale_ * wall_s);
    seen_s_ = std::max(seen_s_, t_s);
    jitter_s_ = std::max(jitter_s_, offset_ + scale_ * wall_s - t_s);
  }

  /// A command reached the rig `late_s` after it was due there (rig s).
  void observe_late_command(double late_s) { command_lateness_s_ = std::max(command_lateness_s_, late_s); }

  /// The rig's time now (rig s); −inf before the first message.
  double now(double wall_s) {
    forget(wall_s);
    return std::max(seen_s_, offset_ + scale_ * wall_s);
  }
  /// The latest rig time stamped on any message (rig s).
  double seen() const { return seen_s_; }
  double jitter_s() const { return jitter_s_; }
  double command_lateness_s() const { return command_lateness_s_; }
  double time_scale() const { return scale_; }

 private:
  void forget(double wall_s) {
    if (std::isfinite(last_wall_s_) && wall_s > last_wall_s_) {
      const double dt_rig = scale_ * (wall_s - last_wall_s_);
      offset_ -= drift_ * dt_rig;
      const double decay = std::exp2(-dt_rig / half_life_s_);
      jitter_s_ *= decay;
      command_lateness_s_ *= decay;
    }
    last_wall_s_ = std::max(last_wall_s_, wall_s);
  }

  double scale_, drift_, half_life_s_;
  double offset_ = -std::numeric_limits<double>::infinity();
  double seen_s_ = -std::numeric_limits<double>::infinity();
  double jitter_s_ = 0, command_lateness_s_ = 0;
  double last_wall_s_ = -std::numeric_limits<double>::infinity();
};

}  // namespace cafes::control
