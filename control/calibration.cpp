// Calibration of a rig from pose and command logs (control/calibration.hpp).
#include "cafes/control/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cafes/control/calibration_problem.hpp"
#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"
#include "cafes/core/json_view.hpp"

namespace cafes::control {

namespace {

using nlohmann::json;

/// Bins of this length average the measured x into the trajectory used by the vertical
/// fit when no command log is given, s.
constexpr double kMeasuredTrajectoryBin_s = 0.1;

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream file;
  std::istream* in = &std::cin;
  if (path != "-") {
    file.open(path);
    if (!file) throw InputError(path, "cannot open the file");
    in = &file;
  }
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(*in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

bool blank(const std::string& s) { return s.find_first_not_of(" \t") == std::string::npos; }

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\"");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\"");
  return s.substr(a, b - a + 1);
}

double parse_number(const std::string& text, const std::string& where) {
  const std::string t = trim(text);
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v)) {
    throw InputError(where, "not a finite number: \"" + t + "\"");
  }
  return v;
}

std::vector<PoseSample> read_csv(const std::vector<std::string>& lines, const std::string& path) {
  std::size_t h = 0;
  while (h < lines.size() && blank(lines[h])) ++h;
  std::vector<std::string> header;
  {
    std::stringstream ss(lines[h]);
    std::string cell;
    while (std::getline(ss, cell, ',')) header.push_back(trim(cell));
  }
  const char* names[] = {"t_s", "cafe", "x_m", "z_m"};
  int col[4] = {-1, -1, -1, -1};
  for (std::size_t c = 0; c < header.size(); ++c) {
    const auto it = std::find_if(std::begin(names), std::end(names), [&](const char* n) { return header[c] == n; });
    if (it == std::end(names)) {
      throw InputError(path + ":" + std::to_string(h + 1), "unknown column \"" + header[c] + "\" (expected t_s,cafe,x_m,z_m)");
    }
    int& slot = col[it - std::begin(names)];
    if (slot >= 0) throw InputError(path + ":" + std::to_string(h + 1), "column \"" + header[c] + "\" twice");
    slot = static_cast<int>(c);
  }
  for (int k = 0; k < 4; ++k) {
    if (col[k] < 0) throw InputError(path + ":" + std::to_string(h + 1), std::string("missing column \"") + names[k] + "\"");
  }
  std::vector<PoseSample> out;
  for (std::size_t n = h + 1; n < lines.size(); ++n) {
    if (blank(lines[n])) continue;
    const std::string where = path + ":" + std::to_string(n + 1);
    std::vector<std::string> cells;
    std::stringstream ss(lines[n]);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (!lines[n].empty() && lines[n].back() == ',') cells.emplace_back();
    if (cells.size() != header.size()) {
      throw InputError(where, std::to_string(cells.size()) + " values for " + std::to_string(header.size()) + " columns");
    }
    PoseSample s;
    s.t_s = parse_number(cells[col[0]], where + " (t_s)");
    s.cafe = trim(cells[col[1]]);
    if (s.cafe.empty()) throw InputError(where + " (cafe)", "empty CAFE id");
    s.x_m = parse_number(cells[col[2]], where + " (x_m)");
    s.z_m = parse_number(cells[col[3]], where + " (z_m)");
    out.push_back(s);
  }
  return out;
}

std::vector<PoseSample> read_json_lines(const std::vector<std::string>& lines, const std::string& path) {
  std::vector<PoseSample> out;
  for (std::size_t n = 0; n < lines.size(); ++n) {
    if (blank(lines[n])) continue;
    const std::string source = path + ":" + std::to_string(n + 1);
    const json j = parse_json(lines[n], source);
    const JsonView v(j, source);
    v.expect_object();
    PoseSample s;
    s.t_s = v.number("t_s");
    s.cafe = v.at("cafe").nonempty_string();
    s.x_m = v.number("x_m");
    s.z_m = v.number("z_m");
    if (const auto c = v.find("clamp")) {
      s.clamp = clamp_report_from_string(c->string());
      if (!s.clamp) c->fail("expected \"lower\", \"stationary\", \"upper\" or \"switching\"");
    }
    v.expect_all_read();
    out.push_back(s);
  }
  return out;
}

}  // namespace

std::vector<PoseSample> read_pose_log(const std::string& path) {
  const std::vector<std::string> lines = read_lines(path);
  const auto first = std::find_if(lines.begin(), lines.end(), [](const std::string& l) { return !blank(l); });
  if (first == lines.end()) throw InputError(path, "the log is empty");
  const bool is_json = (*first)[first->find_first_not_of(" \t")] == '{';
  std::vector<PoseSample> out = is_json ? read_json_lines(lines, path) : read_csv(lines, path);
  if (out.empty()) throw InputError(path, "no samples");
  std::map<std::string, double> last;
  for (std::size_t k = 0; k < out.size(); ++k) {
    auto [it, fresh] = last.emplace(out[k].cafe, out[k].t_s);
    if (!fresh) {
      if (out[k].t_s < it->second) {
        throw InputError(path, "CAFE \"" + out[k].cafe + "\": time runs backwards at t_s = " + std::to_string(out[k].t_s));
      }
      it->second = out[k].t_s;
    }
  }
  return out;
}

std::vector<LoggedCommand> read_command_log(const std::string& path) {
  std::vector<LoggedCommand> out;
  const std::vector<std::string> lines = read_lines(path);
  for (std::size_t n = 0; n < lines.size(); ++n) {
    if (blank(lines[n])) continue;
    const std::string source = path + ":" + std::to_string(n + 1);
    const json j = parse_json(lines[n], source);
    const JsonView v(j, source);
    v.expect_object();
    const std::string type = v.at("type").nonempty_string();
    if (type != "clamp" && type != "stop") continue;
    LoggedCommand c;
    c.sent_s = v.number("sent_s");
    json message = j;
    message.erase("sent_s");
    const Message m = message_from_json(message, source);
    if (const auto* cm = std::get_if<ClampMessage>(&m)) {
      c.id = cm->id;
      c.cafe = cm->cafe;
      c.clamp = cm->clamp;
      c.effect_s = cm->effect_s;
    } else {
      c.stop = true;
      c.cafe = std::get<StopMessage>(m).cafe;
    }
    out.push_back(c);
  }
  return out;
}

namespace {

/// The cam starts each CAFE made, reconstructed from the commands the way the rig treats
/// them (docs/control.md: the cam starts engage_delay before the effect asked for, at once
/// when that has passed; a re-sent id replaces the pending one until its cam has started;
/// a stop cancels what has not started and clamps the stationary cable a switch time after
/// the last start at the earliest).
std::vector<std::vector<CamStart>> cam_starts(const Scenario& sc, const std::vector<LoggedCommand>& commands) {
  const int n = static_cast<int>(sc.cafes.size());
  const double nominal = sc.rig.clamp.engage_delay_s, sw = sc.rig.clamp.switch_time_s;
  std::vector<std::vector<CamStart>> starts(n);
  std::vector<std::vector<LoggedCommand>> sent(n);
  for (const LoggedCommand& c : commands) {
    if (c.stop && c.cafe == "*") {
      for (auto& s : sent) s.push_back(c);
      continue;
    }
    const int i = sc.cafe_index(c.cafe);
    if (i < 0) throw InputError("--commands", "command for CAFE \"" + c.cafe + "\", not in the scenario");
    sent[i].push_back(c);
  }
  for (int i = 0; i < n; ++i) {
    std::stable_sort(sent[i].begin(), sent[i].end(),
                     [](const LoggedCommand& a, const LoggedCommand& b) { return a.sent_s < b.sent_s; });
    struct Pending {
      std::string id;
      CamStart start;
    };
    std::vector<Pending> pending;  // clamps not started by the time the last command was sent
    std::vector<CamStart>& done = starts[i];
    std::set<std::string> started;
    const auto settle = [&](double until) {  // pending cams that have started by `until`
      std::stable_sort(pending.begin(), pending.end(),
                       [](const Pending& a, const Pending& b) { return a.start.start_s < b.start.start_s; });
      while (!pending.empty() && pending.front().start.start_s <= until) {
        done.push_back(pending.front().start);
        started.insert(pending.front().id);
        pending.erase(pending.begin());
      }
    };
    for (const LoggedCommand& c : sent[i]) {
      settle(c.sent_s);
      if (c.stop) {
        pending.clear();
        const ClampState target = done.empty() ? ClampState::stationary : done.back().clamp;
        if (target == ClampState::stationary) continue;
        const double last = done.back().start_s;
        pending.push_back({"", {std::max(c.sent_s, last + sw), ClampState::stationary}});
        continue;
      }
      const CamStart s{std::max(c.effect_s - nominal, c.sent_s), c.clamp};
      const auto same = std::find_if(pending.begin(), pending.end(), [&](const Pending& p) { return p.id == c.id; });
      if (same != pending.end()) {
        same->start = s;  // re-timed before its cam started
      } else if (!started.count(c.id)) {  // a re-send after the cam started is refused
        pending.push_back({c.id, s});
      }
    }
    settle(std::numeric_limits<double>::infinity());
  }
  return starts;
}

double median_interval(const std::vector<PoseSample>& poses, const std::string& cafe) {
  std::vector<double> dt;
  double last = std::numeric_limits<double>::quiet_NaN();
  for (const PoseSample& p : poses) {
    if (p.cafe != cafe) continue;
    if (std::isfinite(last) && p.t_s > last) dt.push_back(p.t_s - last);
    last = p.t_s;
  }
  if (dt.empty()) return 0;
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  return dt[dt.size() / 2];
}

std::vector<double> correlation_of(const std::vector<double>& cov, int n, int k) {
  std::vector<double> c(static_cast<std::size_t>(k) * k, 0.0);
  for (int a = 0; a < k; ++a) {
    for (int b = 0; b < k; ++b) {
      const double d = std::sqrt(cov[a * n + a] * cov[b * n + b]);
      c[a * k + b] = a == b ? 1.0 : (d > 0 && std::isfinite(d) ? cov[a * n + b] / d : 0.0);
    }
  }
  return c;
}

Estimate& estimate(CalibrationResult& r, const std::string& name) {
  for (Estimate& e : r.estimates) {
    if (e.name == name) return e;
  }
  throw std::logic_error("no estimate " + name);
}

/// The parameters of each fit, and what a parameter not estimated says instead.
constexpr const char* kKinematic[] = {"drive.speed_mps", "clamp.engage_delay_s"};
constexpr const char* kVertical[] = {"cables.pretension_N", "damping_N_s_per_m", "midspan_stiffness_N_per_m"};
template <std::size_t N>
void not_estimated(CalibrationResult& r, const char* const (&names)[N], const std::string& why) {
  for (const char* name : names) estimate(r, name).method = "not estimated" + why;
}

void set_estimate(Estimate& e, double value, double std_error, const std::string& method) {
  if (!std::isfinite(std_error)) {
    e.method = "not determined by the data (" + method + ")";
    return;
  }
  e.value = value;
  e.std_error = std_error;
  e.estimated = true;
  e.method = method;
}

}  // namespace

CalibrationResult calibrate(const Scenario& sc, const std::vector<PoseSample>& poses,
                            const std::vector<LoggedCommand>& commands, const CalibrationOptions& options) {
  CAFES_REQUIRE(options.vertical_window_s > 0 && options.max_position_samples > 10,
                "vertical window " << options.vertical_window_s << " s, " << options.max_position_samples << " samples");
  const int n = static_cast<int>(sc.cafes.size());
  CalibrationResult res;
  res.rig = sc.rig;
  res.samples = static_cast<int>(poses.size());
  res.commands = static_cast<int>(commands.size());
  const Rig& prior = sc.rig;
  res.estimates = {
      {"drive.speed_mps", prior.drive.speed_mps, prior.drive.speed_mps, 0, false, ""},
      {"clamp.engage_delay_s", prior.clamp.engage_delay_s, prior.clamp.engage_delay_s, 0, false, ""},
      {"clamp.switch_time_s", prior.clamp.switch_time_s, prior.clamp.switch_time_s, 0, false, ""},
      {"cables.pretension_N", prior.cables.pretension_N, prior.cables.pretension_N, 0, false, ""},
      {"damping_N_s_per_m", prior.damping_N_s_per_m, prior.damping_N_s_per_m, 0, false, ""},
      {"midspan_stiffness_N_per_m", 4 * prior.cables.count * prior.cables.pretension_N / prior.span_m,
       4 * prior.cables.count * prior.cables.pretension_N / prior.span_m, 0, false, ""},
  };

  // Samples per CAFE (the log must cover every CAFE of the scenario).
  std::vector<std::vector<const PoseSample*>> per(n);
  double t_first = std::numeric_limits<double>::infinity(), t_last = -t_first;
  for (const PoseSample& p : poses) {
    const int i = sc.cafe_index(p.cafe);
    if (i < 0) throw InputError("log", "CAFE \"" + p.cafe + "\" is not in the scenario");
    per[i].push_back(&p);
    t_first = std::min(t_first, p.t_s);
    t_last = std::max(t_last, p.t_s);
  }
  for (int i = 0; i < n; ++i) {
    if (per[i].size() < 2) throw InputError("log", "CAFE \"" + sc.cafes[i].id + "\" has fewer than 2 samples");
  }
  res.duration_s = t_last - t_first;
  if (t_first < 0) throw InputError("log", "samples before t = 0 (the rig's start): t_s = " + std::to_string(t_first));

  const std::vector<std::vector<CamStart>> starts = cam_starts(sc, commands);
  const bool have_commands = !commands.empty();

  // --- kinematics: drive speed, engage delay (and every CAFE's start position)
  std::vector<CafeMotion> motions(n);
  for (int i = 0; i < n; ++i) {
    motions[i].id = sc.cafes[i].id;
    motions[i].mass_kg = sc.cafes[i].mass_kg;
  }
  bool trajectories = false;
  if (have_commands && options.fit_kinematics) {
    const std::size_t stride = std::max<std::size_t>(1, (poses.size() + options.max_position_samples - 1) /
                                                            static_cast<std::size_t>(options.max_position_samples));
    std::vector<PositionSample> xs;
    for (std::size_t k = 0; k < poses.size(); k += stride) xs.push_back({sc.cafe_index(poses[k].cafe), poses[k].t_s, poses[k].x_m});
    std::vector<double> x0(n);
    for (int i = 0; i < n; ++i) x0[i] = per[i].front()->x_m;
    const KinematicProblem problem(starts, xs, prior.drive.speed_mps, prior.clamp.engage_delay_s, x0);
    if (problem.residuals() <= problem.parameters()) throw Infeasible("too few position samples for the kinematic fit");
    const LeastSquaresResult ls = solve_least_squares(problem);
    const int np = problem.parameters();
    res.fits.push_back({"kinematics", ls.status, ls.iterations, problem.residuals(), ls.sigma,
                        {std::begin(kKinematic), std::end(kKinematic)}, correlation_of(ls.covariance, np, 2)});
    if (ls.ok) {
      set_estimate(estimate(res, "drive.speed_mps"), ls.p[0], ls.std_error[0], "least squares on x(t), Ipopt");
      set_estimate(estimate(res, "clamp.engage_delay_s"), ls.p[1], ls.std_error[1], "least squares on x(t), Ipopt");
      const double t_end = std::max(t_last, 1e-3) + 1.0;
      for (int i = 0; i < n; ++i) motions[i].trajectory = problem.trajectory(ls.p.data(), i, t_end);
      trajectories = true;
    } else {
      // a fit that did not converge estimates nothing: the rig keeps its values
      not_estimated(res, kKinematic, ": the kinematic fit did not converge (" + ls.status + ")");
    }
  } else {
    not_estimated(res, kKinematic, ": needs the command log");
  }
  if (!trajectories) {
    // the measured x, averaged over short bins
    for (int i = 0; i < n; ++i) {
      std::vector<Knot>& k = motions[i].trajectory;
      double sum = 0, tsum = 0;
      int count = 0;
      double bin = std::floor(per[i].front()->t_s / kMeasuredTrajectoryBin_s);
      const auto flush = [&] {
        if (count == 0) return;
        const double t = k.empty() ? 0.0 : tsum / count;
        if (k.empty() || t > k.back().t_s) k.push_back({t, sum / count});
        sum = tsum = 0, count = 0;
      };
      for (const PoseSample* p : per[i]) {
        const double b = std::floor(p->t_s / kMeasuredTrajectoryBin_s);
        if (b != bin) flush(), bin = b;
        sum += p->x_m, tsum += p->t_s, ++count;
      }
      flush();
    }
  }
  for (int i = 0; i < n; ++i) {
    for (Knot& k : motions[i].trajectory) k.position_m = std::clamp(k.position_m, 1e-6 * prior.span_m, (1 - 1e-6) * prior.span_m);
  }

  // --- switch time: how long each cam move is reported "switching"
  {
    std::vector<double> mid, width;
    for (int i = 0; i < n; ++i) {
      const auto& s = per[i];
      if (std::none_of(s.begin(), s.end(), [](const PoseSample* p) { return p->clamp.has_value(); })) continue;
      const auto switching = [&](std::size_t k) { return s[k]->clamp && *s[k]->clamp == ClampReport::switching; };
      if (have_commands) {
        for (const CamStart& c : starts[i]) {
          std::size_t k = std::lower_bound(s.begin(), s.end(), c.start_s - 1e-9,
                                           [](const PoseSample* p, double t) { return p->t_s < t; }) - s.begin();
          if (k >= s.size()) continue;
          if (!switching(k)) {
            mid.push_back(0.5 * (s[k]->t_s - c.start_s));
            width.push_back(s[k]->t_s - c.start_s);
            continue;
          }
          while (k + 1 < s.size() && switching(k + 1)) ++k;
          if (k + 1 >= s.size()) continue;
          const double lo = s[k]->t_s - c.start_s, hi = s[k + 1]->t_s - c.start_s;
          mid.push_back(0.5 * (lo + hi));
          width.push_back(hi - lo);
        }
      } else {
        for (std::size_t k = 1; k + 1 < s.size(); ++k) {
          if (!switching(k) || switching(k - 1)) continue;
          std::size_t e = k;
          while (e + 1 < s.size() && switching(e + 1)) ++e;
          if (e + 1 >= s.size()) break;
          const double lo = s[e]->t_s - s[k]->t_s, hi = s[e + 1]->t_s - s[k - 1]->t_s;
          mid.push_back(0.5 * (lo + hi));
          width.push_back(hi - lo);
          k = e;
        }
      }
    }
    Estimate& e = estimate(res, "clamp.switch_time_s");
    if (!mid.empty()) {
      double m = 0, var = 0;
      for (std::size_t k = 0; k < mid.size(); ++k) m += mid[k], var += width[k] * width[k] / 12;
      const double K = static_cast<double>(mid.size());
      set_estimate(e, m / K, std::sqrt(var) / K,
                   "mean of the intervals " + std::to_string(mid.size()) + " cam moves were reported switching");
    } else {
      e.method = "not estimated: the log has no clamp reports (twin logs have them)";
    }
  }

  // --- vertical: pretension (and damping) through the dynamic model
  if (options.fit_vertical) {
    const double t_end = std::min(t_last, options.vertical_window_s);
    double dt = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      const double d = median_interval(poses, sc.cafes[i].id);
      if (d > 0) dt = std::min(dt, d);
    }
    std::vector<DeflectionSample> zs;
    for (const PoseSample& p : poses) {
      if (p.t_s <= t_end) zs.push_back({sc.cafe_index(p.cafe), p.t_s, p.z_m});
    }
    const bool fit_damping = trajectories;
    const int np = fit_damping ? 2 : 1;
    if (!std::isfinite(dt) || t_end <= 0 || static_cast<int>(zs.size()) <= np) {
      throw Infeasible("too few deflection samples for the vertical fit");
    }
    const VerticalProblem problem(prior, motions, zs, dt, t_end, fit_damping);
    const LeastSquaresResult ls = solve_least_squares(problem);
    const std::string how = "least squares on z(t) of the dynamic model over [0, " + std::to_string(t_end) + "] s, Ipopt";
    if (!ls.ok) {
      not_estimated(res, kVertical, ": the vertical fit did not converge (" + ls.status + ")");
    } else {
      set_estimate(estimate(res, "cables.pretension_N"), ls.p[0], ls.std_error[0], how);
      const double kf = 4.0 * prior.cables.count / prior.span_m;
      set_estimate(estimate(res, "midspan_stiffness_N_per_m"), kf * ls.p[0], kf * ls.std_error[0],
                   "4 x count x pretension / span (a single CAFE at midspan on a taut line)");
      if (fit_damping) {
        set_estimate(estimate(res, "damping_N_s_per_m"), ls.p[1], ls.std_error[1], how);
      } else {
        estimate(res, "damping_N_s_per_m").method = "not estimated: needs the command log (the transients follow the clamp events)";
      }
    }
    std::vector<std::string> names{"cables.pretension_N"};
    if (fit_damping) names.push_back("damping_N_s_per_m");
    res.fits.push_back({"vertical", ls.status, ls.iterations, problem.residuals(), ls.sigma, names,
                        correlation_of(ls.covariance, np, np)});
  } else {
    not_estimated(res, kVertical, " (vertical fit off)");
  }

  // The rig with the estimates, each taken only when the rig stays a valid rig document (a
  // pretension above the breaking load, say, from a log that is not of this rig): otherwise the
  // parameter keeps its value and its estimate says why. Validated once with all of them; one
  // by one only when that fails.
  struct Setter {
    const char* name;
    void (*set)(Rig&, double);
  };
  static constexpr Setter kSetters[] = {
      {"drive.speed_mps",
       [](Rig& r, double v) {
         r.drive.speed_mps = v;
         r.drive.roller_radius_m.reset();
         r.drive.roller_speed_rad_s.reset();
       }},
      {"clamp.engage_delay_s", [](Rig& r, double v) { r.clamp.engage_delay_s = std::max(0.0, v); }},
      {"clamp.switch_time_s", [](Rig& r, double v) { r.clamp.switch_time_s = v; }},
      {"cables.pretension_N", [](Rig& r, double v) { r.cables.pretension_N = v; }},
      {"damping_N_s_per_m", [](Rig& r, double v) { r.damping_N_s_per_m = std::max(0.0, v); }},
  };
  const auto problem = [](const Rig& r) -> std::string {
    try {
      rig_from_json(JsonView(rig_to_json(r), "the calibrated rig"));
    } catch (const InputError& bad) {
      return bad.where() + ": " + bad.reason();
    }
    return {};
  };
  Rig all = res.rig;
  for (const Setter& s : kSetters) {
    if (const Estimate& e = estimate(res, s.name); e.estimated) s.set(all, e.value);
  }
  if (problem(all).empty()) {
    res.rig = std::move(all);
    return res;
  }
  const auto not_taken = [](Estimate& e, const std::string& why) {
    e.estimated = false;
    e.method = "not taken: " + why + "; the fit: " + e.method;
    e.value = e.prior;
    e.std_error = 0;
  };
  for (const Setter& s : kSetters) {
    Estimate& e = estimate(res, s.name);
    if (!e.estimated) continue;
    Rig with = res.rig;
    s.set(with, e.value);
    if (const std::string why = problem(with); !why.empty()) {
      not_taken(e, fmt("%.6g", e.value) + " would make the rig invalid (" + why + ")");
      continue;
    }
    res.rig = std::move(with);
  }
  if (Estimate& k = estimate(res, "midspan_stiffness_N_per_m"); k.estimated && !estimate(res, "cables.pretension_N").estimated)
    not_taken(k, "as the pretension was not");
  return res;
}

json to_json(const CalibrationResult& r) {
  json est = json::array();
  for (const Estimate& e : r.estimates) {
    est.push_back({{"name", e.name}, {"prior", e.prior}, {"value", e.value}, {"std_error", e.std_error},
                   {"estimated", e.estimated}, {"method", e.method}});
  }
  json fits = json::array();
  for (const CalibrationFit& f : r.fits) {
    json corr = json::array();
    const std::size_t k = f.parameters.size();
    for (std::size_t a = 0; a < k; ++a) {
      corr.push_back(std::vector<double>(f.correlation.begin() + a * k, f.correlation.begin() + (a + 1) * k));
    }
    fits.push_back({{"name", f.name}, {"status", f.status}, {"iterations", f.iterations}, {"samples", f.samples},
                    {"rms_residual_m", f.rms_residual_m}, {"parameters", f.parameters}, {"correlation", corr}});
  }
  return {{"format", "cafes.calibration/1"}, {"rig", r.rig.name}, {"samples", r.samples}, {"commands", r.commands},
          {"duration_s", r.duration_s}, {"estimates", est}, {"fits", fits}};
}

}  // namespace cafes::control
