// The integration loop of the dynamics: Odeint dense output between restart times,
// probes at the samples, settling of every clamp event. The line is integrated in parts:
// without drive compliance and cable nodes, the CAFEs between two neighbouring pinned
// points (anchors, supports) move independently of the rest of the line, so each such bay
// is its own ODE with its own step size and restarts (a fast transient in one bay does not
// make every other bay take its small steps).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "cafes/core/cancel.hpp"
#include "cafes/core/parallel.hpp"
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

/// CAFEs first .. first + lay.n − 1 integrated as one ODE: the whole model, or a bay.
struct Part {
  const DynamicsModel* model = nullptr;  ///< the whole model, or a bay model (bay_model())
  Layout lay;
  int first = 0;      ///< index of the part's first CAFE in the whole model
  double x0_m = 0;    ///< where the part's model starts on the line, m (its x = line x − x0_m)
};

/// The model of the CAFEs between two pinned points from_m < to_m of the line: anchors at
/// both ends, no supports, the whole line's cable constants (which depend on its span).
DynamicsModel bay_model(const DynamicsModel& m, double from_m, double to_m) {
  DynamicsModel b;
  b.rig = m.rig;
  b.rig.cables.stiffness_N_per_m = m.rig.paper_stiffness_N_per_m();
  b.rig.cables.EA_N = m.rig.axial_stiffness_N();
  b.rig.span_m = to_m - from_m;
  b.rig.supports_m.clear();
  b.options = m.options;
  b.damping_N_s_per_m = m.damping_N_s_per_m;
  b.cable_mass_per_m_kg = m.cable_mass_per_m_kg;
  b.self_weight = m.self_weight;
  b.gravity_normal_mps2 = m.gravity_normal_mps2;
  b.gravity_along_mps2 = m.gravity_along_mps2;
  b.drive_EA_N = m.drive_EA_N;
  b.implicit = m.implicit;
  return b;
}

/// Times in (0, t_end) at which a CAFE reaches or leaves an intermediate support: the
/// pinned points that split the line into bays change only there.
std::vector<double> support_crossings(const DynamicsModel& m, double t_end) {
  const std::vector<double>& sup = m.rig.supports_m;
  std::vector<double> all;
  for (const CafeMotion& c : m.cafes) {
    const std::vector<Knot>& k = c.trajectory;
    for (std::size_t j = 0; j + 1 < k.size(); ++j) {
      const double p0 = k[j].position_m, p1 = k[j + 1].position_m, dt = k[j + 1].t_s - k[j].t_s;
      if (dt <= 0 || p0 == p1) continue;
      for (auto it = std::lower_bound(sup.begin(), sup.end(), std::min(p0, p1)); it != sup.end() && *it <= std::max(p0, p1); ++it) {
        all.push_back(k[j].t_s + (*it - p0) / (p1 - p0) * dt);
      }
    }
  }
  std::sort(all.begin(), all.end());
  std::vector<double> out;
  for (double t : all) {
    if (t > 1e-9 && t < t_end - 1e-9 && (out.empty() || t - out.back() > 1e-9)) out.push_back(t);
  }
  return out;
}

/// Tension of a straight segment between two pinned points (total over the cables), N.
double straight_tension_N(const DynamicsModel& m, double chord_m) {
  const double D = std::max(chord_m, kMinPinnedChord_m);
  return SegmentLaw(m, 1)(D, 0.0, D, 0.0).T_N;
}

/// The bays at time t: CAFEs between neighbouring pinned points (a CAFE exactly on a support
/// belongs to the bay left of it, models/detail/dynamics_forces.cpp), and the largest tension
/// of the straight segments between two pinned points with no CAFE between.
void bays_at(const DynamicsModel& m, double t, std::map<std::pair<double, double>, DynamicsModel>& models,
             std::vector<Part>& parts, double& straight_max_N) {
  const int n = static_cast<int>(m.cafes.size());
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = position_at(m.cafes[i].trajectory, t);
  std::vector<double> pins{0.0};
  pins.insert(pins.end(), m.rig.supports_m.begin(), m.rig.supports_m.end());
  pins.push_back(m.rig.span_m);
  parts.clear();
  for (int i = 0; i < n; ++i) {
    const auto right = std::lower_bound(pins.begin(), pins.end(), x[i]);  // the first pin at or right of CAFE i
    const double from = *(right - 1), to = *right;
    if (!parts.empty() && parts.back().x0_m == from) {
      ++parts.back().lay.n;
      continue;
    }
    auto it = models.find({from, to});
    if (it == models.end()) it = models.emplace(std::make_pair(from, to), bay_model(m, from, to)).first;
    Part p;
    p.model = &it->second;
    p.first = i;
    p.x0_m = from;
    p.lay.n = 1;
    parts.push_back(p);
  }
  straight_max_N = 0;
  for (std::size_t j = 1; j < pins.size(); ++j) {
    const auto inside = std::upper_bound(x.begin(), x.end(), pins[j - 1]);  // the first CAFE right of pin j − 1
    if (inside == x.end() || *inside > pins[j]) {
      straight_max_N = std::max(straight_max_N, straight_tension_N(m, pins[j] - pins[j - 1]));
    }
  }
  for (Part& p : parts) {
    p.lay.V = p.lay.n;
    p.lay.size = 2 * p.lay.n;
  }
}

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

  // Output sample times: k·dt below t_end, then t_end itself.
  const long long samples = sample_count(t_end, settings.dt_s);
  const long long last_sample = samples - 1;
  const auto sample_time = [&](long long k) { return k == last_sample ? t_end : static_cast<double>(k) * settings.dt_s; };
  if (settings.record_series) {
    res.t_s.resize(samples);
    for (long long k = 0; k < samples; ++k) res.t_s[k] = sample_time(k);
    res.x_m.assign(samples * n, 0.0);
    res.z_m.assign(samples * n, 0.0);
    res.max_tension_total_N.assign(samples, 0.0);
  }
  if (settings.record_states) res.states.resize(samples);
  /// The first sample after t (the samples at t belong to the time before it).
  const auto first_sample_after = [&](double t) {
    long long k = std::max(0LL, static_cast<long long>(std::floor(t / settings.dt_s)) - 1);
    while (k <= last_sample && sample_time(k) <= t + 1e-12) ++k;
    return k;
  };

  // Initial state: static equilibrium at the start positions.
  Vec x0(n);
  for (int i = 0; i < n; ++i) x0[i] = nominal_position_m(model, i, 0.0);
  DynamicsState s0 = settings.initial ? *settings.initial : static_equilibrium(model, x0, 0.0);
  CAFES_REQUIRE(static_cast<int>(s0.z_m.size()) == n && static_cast<int>(s0.node_z_m.size()) == lay.M,
                "initial state has " << s0.z_m.size() << " CAFEs and " << s0.node_z_m.size() << " nodes");
  if (s0.x_m.size() != static_cast<std::size_t>(n)) s0.x_m = x0;
  if (s0.xdot_mps.size() != static_cast<std::size_t>(n)) s0.xdot_mps.assign(n, 0.0);
  Vec y = pack(lay, s0);  // the whole line's state, kept between the parts' integrations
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

  // Clamp event windows: a group of events (within 1e-9 s of its first) opens at its first
  // time and closes when the next group opens; each CAFE feeds its own events' trackers.
  const std::size_t E = res.events.size();
  std::vector<double> ev_open(E), ev_close(E, std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < E;) {
    const double tg = res.events[k].t_s;
    std::size_t j = k;
    while (j < E && res.events[j].t_s <= tg + 1e-9) ev_open[j++] = tg;
    for (std::size_t q = k; q < j; ++q) ev_close[q] = j < E ? res.events[j].t_s : ev_close[q];
    k = j;
  }
  std::vector<std::vector<int>> cafe_events(n);
  for (std::size_t k = 0; k < E; ++k) cafe_events[res.events[k].cafe].push_back(static_cast<int>(k));
  std::vector<std::size_t> next_event(n, 0);
  std::vector<std::vector<SettleTracker>> trackers(n);
  const auto close_tracker = [&](const SettleTracker& tr, double t_close) {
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
  };
  const auto track = [&](int i, double t, double dev) {
    std::vector<SettleTracker>& open = trackers[i];
    const std::vector<int>& mine = cafe_events[i];
    while (true) {
      if (!open.empty() && ev_close[open.front().event] <= t + 1e-12) {
        for (const SettleTracker& tr : open) close_tracker(tr, ev_close[tr.event]);
        open.clear();
      }
      if (next_event[i] < mine.size() && ev_open[mine[next_event[i]]] <= t + 1e-12) {
        SettleTracker tr;
        tr.event = mine[next_event[i]++];
        open.push_back(tr);
        continue;
      }
      break;
    }
    for (SettleTracker& tr : open) tr.add(t, dev);
  };

  // Epochs: the whole run, or (bays) the intervals between support crossings.
  const bool by_bay = model.options.split_bays && !lay.compliance && lay.N == 0 && !model.rig.supports_m.empty() && n > 0;
  std::vector<double> epochs{0.0};
  if (by_bay) {
    const std::vector<double> crossings = support_crossings(model, t_end);
    epochs.insert(epochs.end(), crossings.begin(), crossings.end());
  }
  epochs.push_back(t_end);
  std::vector<std::vector<double>> cafe_breakpoints;  // bays: each CAFE's knots and payload changes
  if (by_bay) {
    cafe_breakpoints.resize(n);
    for (int i = 0; i < n; ++i) {
      std::vector<double>& b = cafe_breakpoints[i];
      for (const Knot& k : model.cafes[i].trajectory) b.push_back(k.t_s);
      for (const PayloadInterval& p : model.cafes[i].payloads) b.push_back(p.start_s), b.push_back(p.end_s);
      std::sort(b.begin(), b.end());
    }
  }
  std::map<std::pair<double, double>, DynamicsModel> bay_models;
  std::vector<Part> parts;
  std::vector<double> h_cafe(std::max(n, 1), 1e-4);  // last step size of each CAFE's part, s

  // Parts run on several threads (the bays are independent; the parts of one CAFE run in
  // turn): each thread has its own scratch and totals, added up at the end (sums and maxima,
  // so the result does not depend on the threads).
  struct Worker {
    std::vector<double> ref_t;  // static reference of the current piece (probes walk it with ref_k)
    std::vector<Vec> ref_z;
    std::size_t ref_k = 0;
    Vec zref, cuts;
    std::vector<std::pair<double, long long>> probes;  // (t, sample index or −1)
    long long steps = 0, evaluations = 0, restarts = 0;
    long long unflushed_steps = 0;  // steps not yet added to steps_flushed
    double peak_tension_N = 0;
    Vec max_tension_N;  // per sample (record_series)
  };
  // The steps of all threads, added every 256 steps of each and at the end of each part:
  // the run stops (SimulationLimitExceeded) as soon as they exceed max_steps, so it throws
  // exactly when its steps exceed it and takes at most 256 more per thread.
  std::atomic<long long> steps_flushed{0};
  const auto flush_steps = [&](Worker& w, double t_s) {
    const long long total = steps_flushed += w.unflushed_steps;
    w.unflushed_steps = 0;
    if (total > settings.max_steps) {
      throw SimulationLimitExceeded("simulation stopped at t = " + std::to_string(t_s) + " s after more than " +
                                    std::to_string(settings.max_steps) + " integrator steps (SimulationSettings::max_steps)");
    }
  };
  const auto count_step = [&](Worker& w, double t_s) {
    ++w.steps;
    if (++w.unflushed_steps == 256) {
      // a signal (exit 130) or the caller stops the simulation
      throw_if_interrupted(settings.terminate, "simulation stopped by its terminate condition");
      flush_steps(w, t_s);
    }
  };

  const auto integrate_part = [&](const Part& part, double T0, double T1, Worker& w) {
    std::vector<double>& ref_t = w.ref_t;
    std::vector<Vec>& ref_z = w.ref_z;
    std::size_t& ref_k = w.ref_k;
    Vec &zref = w.zref, &cuts = w.cuts;
    std::vector<std::pair<double, long long>>& probes = w.probes;
    const DynamicsModel& pm = *part.model;
    const Layout& pl = part.lay;
    const bool whole = part.model == &model;
    const int first = part.first, count = pl.n;
    Vec yp;
    if (whole) {
      yp = y;
    } else {
      yp.resize(pl.size);
      for (int k = 0; k < count; ++k) yp[pl.iz(k)] = y[lay.iz(first + k)], yp[pl.ivz(k)] = y[lay.ivz(first + k)];
    }
    // Restart times inside [T0, T1].
    cuts.assign(1, T0);
    if (whole) {
      for (double t : model.breakpoints_s) {
        if (t > T0 + 1e-9 && t < T1 - 1e-9) cuts.push_back(t);
      }
    } else {
      for (int i = first; i < first + count; ++i) {
        const std::vector<double>& b = cafe_breakpoints[i];
        for (auto it = std::upper_bound(b.begin(), b.end(), T0 + 1e-9); it != b.end() && *it < T1 - 1e-9; ++it) cuts.push_back(*it);
      }
      std::sort(cuts.begin(), cuts.end());
      cuts.erase(std::unique(cuts.begin(), cuts.end(), [](double a, double b) { return b - a <= 1e-9; }), cuts.end());
    }
    cuts.push_back(T1);

    Piece piece;
    System sys(pm, pl, &piece, &w.evaluations);
    const auto static_ref = [&](double t) {
      std::size_t& k = ref_k;
      while (k + 1 < ref_t.size() && ref_t[k + 1] < t) ++k;
      if (k + 1 >= ref_t.size()) {
        for (int i = 0; i < count; ++i) zref[i] = ref_z[k][i];
        return;
      }
      const double w = std::clamp((t - ref_t[k]) / (ref_t[k + 1] - ref_t[k]), 0.0, 1.0);
      for (int i = 0; i < count; ++i) zref[i] = ref_z[k][i] + w * (ref_z[k + 1][i] - ref_z[k][i]);
    };
    zref.resize(count);
    const auto probe = [&](double t, const double* yy, long long sample) {
      static_ref(t);
      sys.evaluate_once(yy, t);
      for (int k = 0; k < count; ++k) {
        const int i = first + k;
        const double z = yy[pl.iz(k)];
        const double dev = std::abs(z - zref[k]);
        CafeDynamics& cd = res.cafes[i];
        if (-z > cd.peak_sag_m) cd.peak_sag_m = -z, cd.peak_sag_time_s = t;
        cd.peak_deviation_m = std::max(cd.peak_deviation_m, dev);
        cd.peak_tension_total_N = std::max(cd.peak_tension_total_N, sys.eval.cafe_tension[k]);
        double x, xd;
        if (pl.compliance) {
          x = yy[pl.ix(k)], xd = yy[pl.ivx(k)];
          cd.peak_position_error_m = std::max(cd.peak_position_error_m, std::abs(x - (piece.xr0[k] + piece.vr[k] * (t - piece.t0))));
        } else {
          x = part.x0_m + piece.xr0[k] + piece.vr[k] * (t - piece.t0), xd = piece.vr[k];
        }
        cd.peak_speed_mps = std::max(cd.peak_speed_mps, std::abs(xd));
        track(i, t, dev);
        if (sample >= 0 && settings.record_series) {
          res.x_m[sample * n + i] = x;
          res.z_m[sample * n + i] = z;
        }
        if (sample >= 0 && settings.record_states && !whole) {
          DynamicsState& st = res.states[sample];  // (sized before the parts run)
          st.z_m[i] = z, st.zdot_mps[i] = yy[pl.ivz(k)], st.x_m[i] = x, st.xdot_mps[i] = xd;
        }
      }
      w.peak_tension_N = std::max(w.peak_tension_N, sys.eval.max_tension);
      if (sample >= 0 && settings.record_series) {
        w.max_tension_N[sample] = std::max(w.max_tension_N[sample], sys.eval.max_tension);
      }
      if (sample >= 0 && settings.record_states && whole) res.states[sample] = unpack(pl, piece, t, Vec(yy, yy + pl.size));
    };

    long long next_sample = first_sample_after(T0);
    double h = *std::min_element(h_cafe.begin() + first, h_cafe.begin() + first + std::max(count, 1));
    Vec work(pl.size);
    // One integration piece [t0, t1] with either stepper (dense output: probes between steps).
    const auto integrate_piece = [&](auto& stepper, auto system, double t0, double t1) {
      stepper.initialize(yp, t0, std::min(h, t1 - t0));
      while (stepper.current_time() < t1 - 1e-12) {
        const auto [ta, tb] = stepper.do_step(system);
        count_step(w, ta);
        const double te = std::min(tb, t1);
        probes.clear();
        const double mid = 0.5 * (ta + te);
        if (mid > ta) probes.emplace_back(mid, -1);
        long long end_sample = -1;
        while (next_sample <= last_sample && sample_time(next_sample) <= te + 1e-12) {
          const double ts = sample_time(next_sample);
          if (ts >= te - 1e-12) {
            end_sample = next_sample;
          } else {
            probes.emplace_back(ts, next_sample);
          }
          ++next_sample;
        }
        probes.emplace_back(te, end_sample);
        std::sort(probes.begin(), probes.end());
        for (const auto& [t, sample] : probes) {
          if (t >= tb) {
            work = stepper.current_state();
          } else {
            stepper.calc_state(t, work);
          }
          probe(t, &work[0], sample);
        }
      }
      h = stepper.current_time_step();
      if (stepper.current_time() > t1) {
        stepper.calc_state(t1, yp);
      } else {
        yp = stepper.current_state();
      }
    };
    auto explicit_stepper = odeint::make_dense_output(pm.options.abs_tol, pm.options.rel_tol, odeint::runge_kutta_dopri5<Vec>());
    using Controller = odeint::rosenbrock4_controller<ChainRosenbrock4>;
    odeint::rosenbrock4_dense_output<Controller> implicit_stepper(Controller(pm.options.abs_tol, pm.options.rel_tol));
    const StiffSystem stiff{&sys};
    for (std::size_t pc = 0; pc + 1 < cuts.size(); ++pc) {
      const double t0 = cuts[pc], t1 = cuts[pc + 1];
      piece = piece_from_state(model, first, count, part.x0_m, t0, t1);
      sys.forget();
      if (pl.compliance) {
        piece.a0.resize(n);
        piece.va.resize(n);
        for (int i = 0; i < n; ++i) {
          if (std::abs(piece.vr[i] - v_prev[i]) > 1e-9 || t0 == 0) {
            // Clamp change: the pad grabs the cable where the CAFE is now.
            if (t0 > 0) a_cur[i] = yp[pl.ix(i)];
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
      Vec xs(count);
      Vec zprev;
      for (long long j = 0; j <= J; ++j) {
        const double t = t0 + (t1 - t0) * static_cast<double>(j) / static_cast<double>(J);
        for (int k = 0; k < count; ++k) xs[k] = piece.xr0[k] + piece.vr[k] * (t - t0);
        ref_t[j] = t;
        zprev = solve_static(pm, pl, xs, piece.mass, zprev);
        ref_z[j].assign(zprev.begin(), zprev.begin() + count);
      }
      if (t0 == 0) probe(0.0, yp.data(), 0);
      ++w.restarts;
      if (pm.implicit) {
        integrate_piece(implicit_stepper, stiff, t0, t1);
      } else {
        integrate_piece(explicit_stepper, std::ref(sys), t0, t1);
      }
      if (pl.compliance) {
        for (int i = 0; i < n; ++i) {
          a_cur[i] = piece.a0[i] + piece.va[i] * (t1 - t0);
          v_prev[i] = piece.vr[i];
        }
      }
    }
    flush_steps(w, T1);
    std::fill(h_cafe.begin() + first, h_cafe.begin() + first + std::max(count, 1), h);
    if (whole) {
      y = yp;
    } else {
      for (int k = 0; k < count; ++k) y[lay.iz(first + k)] = yp[pl.iz(k)], y[lay.ivz(first + k)] = yp[pl.ivz(k)];
    }
  };

  // The parts and how long each lives: a part lives while its bay holds the same CAFEs,
  // over consecutive epochs. A part starts when every part its CAFEs come from has ended,
  // so integrating the parts in the order of their start times hands every one its state.
  struct Life {
    Part part;
    double start_s, end_s;
  };
  std::vector<Life> lives, open_lives, next_open;
  for (std::size_t e = 0; e + 1 < epochs.size(); ++e) {
    const double T0 = epochs[e], T1 = epochs[e + 1];
    double straight_max_N = 0;
    if (by_bay) {
      bays_at(model, 0.5 * (T0 + T1), bay_models, parts, straight_max_N);
    } else {
      parts.assign(1, Part{&model, lay, 0, 0.0});
    }
    next_open.clear();
    for (const Part& p : parts) {
      const auto same = std::find_if(open_lives.begin(), open_lives.end(), [&](const Life& l) {
        return l.part.model == p.model && l.part.first == p.first && l.part.lay.n == p.lay.n;
      });
      if (same != open_lives.end()) {
        next_open.push_back(*same);
        next_open.back().end_s = T1;
      } else {
        next_open.push_back(Life{p, T0, T1});
      }
    }
    for (const Life& l : open_lives) {
      const bool goes_on = std::any_of(next_open.begin(), next_open.end(),
                                       [&](const Life& o) { return o.start_s == l.start_s && o.part.first == l.part.first; });
      if (!goes_on) lives.push_back(l);
    }
    std::swap(open_lives, next_open);
    if (straight_max_N > 0) {
      res.peak_tension_total_N = std::max(res.peak_tension_total_N, straight_max_N);
      if (settings.record_series) {
        for (long long k = e == 0 ? 0 : first_sample_after(T0); k <= last_sample && sample_time(k) <= T1 + 1e-12; ++k) {
          res.max_tension_total_N[k] = std::max(res.max_tension_total_N[k], straight_max_N);
        }
      }
    }
  }
  lives.insert(lives.end(), open_lives.begin(), open_lives.end());
  std::stable_sort(lives.begin(), lives.end(), [](const Life& a, const Life& b) { return a.start_s < b.start_s; });
  // Each part waits for the parts its CAFEs come from.
  std::vector<std::vector<std::size_t>> after(lives.size());
  std::vector<std::size_t> last_life(n, lives.size());
  for (std::size_t l = 0; l < lives.size(); ++l) {
    const Part& p = lives[l].part;
    for (int i = p.first; i < p.first + p.lay.n; ++i) {
      if (last_life[i] < l && std::find(after[l].begin(), after[l].end(), last_life[i]) == after[l].end()) after[l].push_back(last_life[i]);
      last_life[i] = l;
    }
  }
  if (settings.record_states && by_bay) {
    for (long long k = 0; k < samples; ++k) {
      DynamicsState& st = res.states[k];
      st.t_s = sample_time(k);
      st.z_m.assign(n, 0.0), st.zdot_mps.assign(n, 0.0), st.x_m.assign(n, 0.0), st.xdot_mps.assign(n, 0.0);
    }
  }
  std::vector<Worker> workers(std::min<std::size_t>(std::max<std::size_t>(lives.size(), 1), static_cast<std::size_t>(resolve_jobs(settings.jobs))));
  for (Worker& w : workers) {
    if (settings.record_series) w.max_tension_N.assign(samples, 0.0);
  }
  parallel_after(lives.size(), after, static_cast<int>(workers.size()),
                 [&](std::size_t l, int w) { integrate_part(lives[l].part, lives[l].start_s, lives[l].end_s, workers[w]); });
  for (const Worker& w : workers) {
    res.steps += w.steps;
    res.rhs_evaluations += w.evaluations;
    res.restarts += w.restarts;
    res.peak_tension_total_N = std::max(res.peak_tension_total_N, w.peak_tension_N);
    for (std::size_t k = 0; k < w.max_tension_N.size(); ++k) {
      res.max_tension_total_N[k] = std::max(res.max_tension_total_N[k], w.max_tension_N[k]);
    }
  }
  for (int i = 0; i < n; ++i) {
    for (const SettleTracker& tr : trackers[i]) close_tracker(tr, t_end);
  }
  for (const CafeDynamics& cd : res.cafes) res.peak_deviation_m = std::max(res.peak_deviation_m, cd.peak_deviation_m);
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.real_time_factor = res.wall_time_s > 0 ? t_end / res.wall_time_s : std::numeric_limits<double>::infinity();
  return res;
}

}  // namespace cafes
