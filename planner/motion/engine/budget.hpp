#pragma once
/// When the search must stop and how far along it is (internal to the planner).
///
/// Anytime mode (work_limit = 0): the clock decides; fraction() is elapsed / limit.
/// Deterministic mode (work_limit > 0): the work counter decides (each evaluation adds
/// what it cost, in job steps), fraction() is work / limit, so the search's phases and
/// its result do not depend on the machine; the clock stays a safety stop.
/// Either way the termination condition is polled and progress is ticked from poll().
#include <chrono>
#include <functional>

#include "cafes/planner/motion/plan.hpp"

namespace cafes::engine {

/// Work units (evaluated job steps, Budget::count) a current CPU does in about a second: the
/// scale of PlanOptions::effort.
constexpr double kWorkPerSecond = 5.0e6;

class Budget {
 public:
  using Clock = std::chrono::steady_clock;
  Budget(Clock::time_point start, double time_limit_s, double work_limit, std::function<bool()> terminate)
      : start_(start), limit_s_(time_limit_s), work_limit_(work_limit), terminate_(std::move(terminate)) {}

  /// Reads the clock, polls the termination condition and ticks progress; true when the
  /// search must stop (sticky). Cheap enough to call every few microseconds.
  bool poll() {
    if (reason_ != StopReason::none) return true;
    const Clock::time_point now = Clock::now();
    elapsed_s_ = std::chrono::duration<double>(now - start_).count();
    if (terminate_ && terminate_()) return stop(StopReason::cancelled);
    if (elapsed_s_ + reserve_s_ >= limit_s_) return stop(StopReason::time_limit);
    if (work_limit_ > 0 && work_ >= work_limit_) return stop(StopReason::work_limit);
    if (tick_ && elapsed_s_ >= next_tick_s_) {
      next_tick_s_ = elapsed_s_ + tick_interval_s_;
      tick_();
    }
    return false;
  }
  /// True when stopped (no clock read).
  bool stopped() const { return reason_ != StopReason::none; }
  bool stop(StopReason why) {
    if (reason_ == StopReason::none) reason_ = why;
    return true;
  }
  StopReason reason() const { return reason_; }
  /// Counts one evaluation of `units` of work (its job steps).
  void count(double units) {
    work_ += units;
    ++evaluations_;
  }
  /// Counts work that is not an evaluation (a move that was tried and refused).
  void spend(double units) { work_ += units; }
  long long evaluations() const { return evaluations_; }
  /// How far along the search is, in [0, 1].
  double fraction() const {
    const double f = work_limit_ > 0 ? work_ / work_limit_ : elapsed_s_ / std::max(1e-9, limit_s_ - reserve_s_);
    return f < 0 ? 0 : f > 1 ? 1 : f;
  }
  bool deterministic() const { return work_limit_ > 0; }
  /// The work limit (0: none).
  double work_limit() const { return work_limit_; }
  double elapsed_s() const { return elapsed_s_; }
  double time_limit_s() const { return limit_s_; }
  /// Time kept free at the end of the limit (for recording the best timetable), s.
  void reserve(double s) { reserve_s_ = s; }
  void on_tick(std::function<void()> tick, double interval_s) {
    tick_ = std::move(tick);
    tick_interval_s_ = interval_s;
    next_tick_s_ = interval_s;
  }

 private:
  Clock::time_point start_;
  double limit_s_;
  double work_limit_;
  std::function<bool()> terminate_;
  std::function<void()> tick_;
  double tick_interval_s_ = 0.25, next_tick_s_ = 0.25;
  double elapsed_s_ = 0, reserve_s_ = 0, work_ = 0;
  long long evaluations_ = 0;
  StopReason reason_ = StopReason::none;
};

}  // namespace cafes::engine
