// The integration loop of the dynamics: Odeint dense output between restart times,
// probes at the samples, settling of every clamp event.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "cafes/core/cancel.hpp"
#include "cafes/core/error.hpp"
#include "cafes/models/detail/dynamics_forces.hpp"
#include "cafes/models/detail/dynamics_rosenbrock.hpp"

#include <boost/numeric/odeint.hpp>

namespace cafes {

namespace {

/// Spacing of the static reference z_static(t) while CAFEs move, s (linear in between).
constexpr double kStaticReferenceStep_s = 0.02;

namespace odeint = boost::numeric::odeint;
using namespace dynamics_detail;

/// Settling tracker of one clamp event: peak deviation and the suffix maxima of |dev|.
struct SettleTracker {
  int event = -1;
  double peak = 0;
  std::vector<std::pair<double, double>> stack;  // (t, dev), dev strictly decreasing
  void add(double t, double dev) {
    peak = std::max(peak, dev);
    while (!stack.empty() && stack.back().second <= dev) stack.pop_back();
    stack.emplace_back(t, dev);
  }
};

}  // namespace

long long sample_count(double t_end_s, double dt_s) {
  CAFES_REQUIRE(dt_s > 0 && std::isfinite(dt_s) && t_end_s > 0 && std::isfinite(t_end_s),
                "t_end_s = " << t_end_s << ", dt_s = " << dt_s);
  const double below = std::ceil(t_end_s / dt_s - 1e-9);  // k·dt < t_end − 1e-9·dt
  CAFES_REQUIRE(below < 9e18, "t_end_s / dt_s = " << t_end_s / dt_s << " samples");
  return static_cast<long long>(std::max(1.0, below)) + 1;
}

SimulationResult simulate(const DynamicsModel& model, const SimulationSettings& settings) {
  const auto wall0 = std::chrono::steady_clock::now();
  CAFES_REQUIRE(settings.dt_s > 0 && std::isfinite(settings.dt_s), "dt_s = " << settings.dt_s);
  CAFES_REQUIRE(settings.tail_s >= 0, "tail_s = " << settings.tail_s);
  const Layout lay = layout_of(model);
  const int n = lay.n;
  const double t_end = settings.t_end_s.value_or(model.last_motion_s + settings.tail_s);
  CAFES_REQUIRE(t_end > 0 && std::isfinite(t_end), "t_end_s = " << t_end);
  CAFES_REQUIRE(static_cast<double>(sample_count(t_end, settings.dt_s)) <= static_cast<double>(settings.max_samples),
                "t_end_s / dt_s = " << t_end / settings.dt_s << " samples exceeds max_samples = " << settings.max_samples);

  SimulationResult res;
  res.duration_s = t_end;
  res.events = model.events;
  res.cafes.resize(n);
  for (int i = 0; i < n; ++i) res.cafes[i].id = model.cafes[i].id;
  for (std::size_t k = 0; k < res.events.size(); ++k) {
    if (res.events[k].t_s <= t_end) res.cafes[res.events[k].cafe].events.push_back(static_cast<int>(k));
  }

  // Restart times.
  std::vector<double> cuts{0.0};
  for (double t : model.breakpoints_s) {
    if (t < t_end - 1e-9) cuts.push_back(t);
  }
  cuts.push_back(t_end);

  // Initial state: static equilibrium at the start positions.
  Vec x0(n);
  for (int i = 0; i < n; ++i) x0[i] = nominal_position_m(model, i, 0.0);
  DynamicsState s0 = settings.initial ? *settings.initial : static_equilibrium(model, x0, 0.0);
  CAFES_REQUIRE(static_cast<int>(s0.z_m.size()) == n && static_cast<int>(s0.node_z_m.size()) == lay.M,
                "initial state has " << s0.z_m.size() << " CAFEs and " << s0.node_z_m.size() << " nodes");
  if (s0.x_m.size() != static_cast<std::size_t>(n)) s0.x_m = x0;
  if (s0.xdot_mps.size() != static_cast<std::size_t>(n)) s0.xdot_mps.assign(n, 0.0);
  Vec y = pack(lay, s0);
  Vec a_cur(n), va_cur(n, 0.0), v_prev(n, 0.0);
  if (lay.compliance && settings.initial && s0.clamp_point_m.size() == static_cast<std::size_t>(n)) {
    a_cur = s0.clamp_point_m;
  } else if (lay.compliance) {
    const Vec m0 = masses_at(model, 0.0);
    for (int i = 0; i < n; ++i) {
      a_cur[i] = x0[i];
      y[lay.ix(i)] = x0[i] - m0[i] * model.gravity_along_mps2 / strand_stiffness(model, x0[i], 0.0);
    }
  }

  Piece piece;
  System sys{&model, lay, &piece, {}, &res.rhs_evaluations};
  auto explicit_stepper = odeint::make_dense_output(model.options.abs_tol, model.options.rel_tol,
                                                    odeint::runge_kutta_dopri5<Vec>());
  using Controller = odeint::rosenbrock4_controller<ChainRosenbrock4>;
  odeint::rosenbrock4_dense_output<Controller> implicit_stepper(Controller(model.options.abs_tol, model.options.rel_tol));
  const StiffSystem stiff{&sys};
  double h = 1e-4;

  // Event windows.
  std::size_t next_event = 0;
  std::vector<SettleTracker> trackers;
  const auto close_trackers = [&](double t_close) {
    for (SettleTracker& tr : trackers) {
      ClampEvent& ev = res.events[tr.event];
      ev.window_end_s = t_close;
      ev.peak_deviation_m = tr.peak;
      const double band = std::max(settings.settle_fraction * tr.peak, settings.settle_floor_m);
      double last = ev.t_s;
      for (auto it = tr.stack.rbegin(); it != tr.stack.rend(); ++it) {
        if (it->second > band) {
          last = it->first;
          break;
        }
      }
      ev.settled = tr.stack.empty() || tr.stack.back().second <= band;
      ev.settling_time_s = std::max(0.0, last - ev.t_s);
      CafeDynamics& cd = res.cafes[ev.cafe];
      cd.settling_time_s = std::max(cd.settling_time_s, ev.settling_time_s);
    }
    trackers.clear();
  };

  // Static reference on a grid inside the current piece.
  // Probes come in increasing time, so the grid is walked with a cursor (ref_k).
  std::vector<double> ref_t;
  std::vector<Vec> ref_z;
  std::size_t ref_k = 0;
  Vec zref(n), dev(n);
  Vec work(lay.size);
  const auto static_ref = [&](double t) {
    std::size_t& k = ref_k;
    while (k + 1 < ref_t.size() && ref_t[k + 1] < t) ++k;
    if (k + 1 >= ref_t.size()) {
      for (int i = 0; i < n; ++i) zref[i] = ref_z[k][i];
      return;
    }
    const double w = std::clamp((t - ref_t[k]) / (ref_t[k + 1] - ref_t[k]), 0.0, 1.0);
    for (int i = 0; i < n; ++i) zref[i] = ref_z[k][i] + w * (ref_z[k + 1][i] - ref_z[k][i]);
  };

  // Output sample times: k·dt below t_end, then t_end itself (generated as they come).
  const long long last_sample = sample_count(t_end, settings.dt_s) - 1;
  const auto sample_time = [&](long long k) { return k == last_sample ? t_end : static_cast<double>(k) * settings.dt_s; };
  long long next_sample = 0;

  const auto probe = [&](double t, const double* yy, bool is_sample) {
    while (next_event < res.events.size() && res.events[next_event].t_s <= t + 1e-12) {
      const double tg = res.events[next_event].t_s;
      close_trackers(tg);
      while (next_event < res.events.size() && res.events[next_event].t_s <= tg + 1e-9) {
        SettleTracker tr;
        tr.event = static_cast<int>(next_event);
        trackers.push_back(tr);
        ++next_event;
      }
    }
    static_ref(t);
    sys.evaluate(yy, t);
    for (int i = 0; i < n; ++i) {
      const double z = yy[lay.iz(i)];
      dev[i] = std::abs(z - zref[i]);
      CafeDynamics& cd = res.cafes[i];
      if (-z > cd.peak_sag_m) cd.peak_sag_m = -z, cd.peak_sag_time_s = t;
      cd.peak_deviation_m = std::max(cd.peak_deviation_m, dev[i]);
      cd.peak_tension_total_N = std::max(cd.peak_tension_total_N, sys.eval.cafe_tension[i]);
      double x, xd;
      if (lay.compliance) {
        x = yy[lay.ix(i)], xd = yy[lay.ivx(i)];
        cd.peak_position_error_m = std::max(cd.peak_position_error_m, std::abs(x - (piece.xr0[i] + piece.vr[i] * (t - piece.t0))));
      } else {
        x = piece.xr0[i] + piece.vr[i] * (t - piece.t0), xd = piece.vr[i];
      }
      cd.peak_speed_mps = std::max(cd.peak_speed_mps, std::abs(xd));
      if (is_sample && settings.record_series) {
        res.x_m.push_back(x);
        res.z_m.push_back(z);
      }
    }
    res.peak_tension_total_N = std::max(res.peak_tension_total_N, sys.eval.max_tension);
    for (SettleTracker& tr : trackers) tr.add(t, dev[res.events[tr.event].cafe]);
    if (is_sample) {
      if (settings.record_series) {
        res.t_s.push_back(t);
        res.max_tension_total_N.push_back(sys.eval.max_tension);
      }
      if (settings.record_states) res.states.push_back(unpack(lay, piece, t, Vec(yy, yy + lay.size)));
    }
  };

  std::vector<std::pair<double, bool>> probes;
  // One integration piece [t0, t1] with either stepper (dense output: probes between steps).
  const auto integrate_piece = [&](auto& stepper, auto system, auto& ys, auto& ws, double t0, double t1) {
    stepper.initialize(ys, t0, std::min(h, t1 - t0));
    while (stepper.current_time() < t1 - 1e-12) {
      if ((res.steps & 255) == 0) throw_if_interrupted();  // a signal stops the simulation (exit 130)
      const auto [ta, tb] = stepper.do_step(system);
      if (++res.steps > settings.max_steps) {
        throw SimulationLimitExceeded("simulation stopped at t = " + std::to_string(ta) + " s after " +
                                 std::to_string(settings.max_steps) + " integrator steps (SimulationSettings::max_steps)");
      }
      const double te = std::min(tb, t1);
      probes.clear();
      const double mid = 0.5 * (ta + te);
      if (mid > ta) probes.emplace_back(mid, false);
      bool end_is_sample = false;
      while (next_sample <= last_sample && sample_time(next_sample) <= te + 1e-12) {
        const double ts = sample_time(next_sample);
        if (ts >= te - 1e-12) {
          end_is_sample = true;
        } else {
          probes.emplace_back(ts, true);
        }
        ++next_sample;
      }
      probes.emplace_back(te, end_is_sample);
      std::sort(probes.begin(), probes.end());
      for (const auto& [t, is_sample] : probes) {
        if (t >= tb) {
          ws = stepper.current_state();
        } else {
          stepper.calc_state(t, ws);
        }
        probe(t, &ws[0], is_sample);
      }
    }
    h = stepper.current_time_step();
    if (stepper.current_time() > t1) {
      stepper.calc_state(t1, ys);
    } else {
      ys = stepper.current_state();
    }
  };
  for (std::size_t pc = 0; pc + 1 < cuts.size(); ++pc) {
    const double t0 = cuts[pc], t1 = cuts[pc + 1];
    piece = piece_from_state(model, lay, t0, t1);
    if (lay.compliance) {
      piece.a0.resize(n);
      piece.va.resize(n);
      for (int i = 0; i < n; ++i) {
        if (std::abs(piece.vr[i] - v_prev[i]) > 1e-9 || pc == 0) {
          // Clamp change: the pad grabs the cable where the CAFE is now.
          if (pc > 0) a_cur[i] = y[lay.ix(i)];
          va_cur[i] = piece.vr[i];
        }
        piece.a0[i] = a_cur[i];
        piece.va[i] = va_cur[i];
      }
    }
    // static reference grid for this piece
    // (one interval when nothing moves: the reference is constant then)
    const bool moving = std::any_of(piece.vr.begin(), piece.vr.end(), [](double v) { return v != 0; });
    const long long J = moving ? std::max(1LL, static_cast<long long>(std::ceil((t1 - t0) / kStaticReferenceStep_s))) : 1;
    CAFES_REQUIRE(J <= settings.max_steps, "static reference grid of " << J << " points over [" << t0 << ", " << t1
                                                                        << "] s exceeds the step limit " << settings.max_steps);
    ref_k = 0;
    ref_t.resize(J + 1);
    ref_z.resize(J + 1);
    Vec xs(n);
    Vec zprev;
    for (long long j = 0; j <= J; ++j) {
      const double t = t0 + (t1 - t0) * static_cast<double>(j) / static_cast<double>(J);
      for (int i = 0; i < n; ++i) xs[i] = piece.xr0[i] + piece.vr[i] * (t - t0);
      ref_t[j] = t;
      zprev = solve_static(model, lay, xs, piece.mass, zprev);
      ref_z[j].assign(zprev.begin(), zprev.begin() + n);
    }
    if (pc == 0) {
      probe(0.0, y.data(), true);
      next_sample = 1;
    }
    ++res.restarts;
    if (model.implicit) {
      integrate_piece(implicit_stepper, stiff, y, work, t0, t1);
    } else {
      integrate_piece(explicit_stepper, std::ref(sys), y, work, t0, t1);
    }
    if (lay.compliance) {
      for (int i = 0; i < n; ++i) {
        a_cur[i] = piece.a0[i] + piece.va[i] * (t1 - t0);
        v_prev[i] = piece.vr[i];
      }
    }
  }
  close_trackers(t_end);
  for (const CafeDynamics& cd : res.cafes) res.peak_deviation_m = std::max(res.peak_deviation_m, cd.peak_deviation_m);
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.real_time_factor = res.wall_time_s > 0 ? t_end / res.wall_time_s : std::numeric_limits<double>::infinity();
  return res;
}

}  // namespace cafes
