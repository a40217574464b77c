// The force model of the dynamics: chain of nodes, segment tensions, drive strands and
// the right-hand side (see models/detail/dynamics_forces.hpp).
#include "cafes/models/detail/dynamics_forces.hpp"

#include <algorithm>
#include <cmath>

#include "cafes/models/kinematics.hpp"

namespace cafes::dynamics_detail {

Layout layout_of(const DynamicsModel& m) {
  Layout L;
  L.n = static_cast<int>(m.cafes.size());
  L.N = m.options.cable_nodes;
  L.M = (L.n + 1) * L.N;
  L.V = L.n + L.M;
  L.compliance = m.options.drive_compliance;
  L.size = 2 * L.V + (L.compliance ? 2 * L.n : 0);
  return L;
}

void trajectory_piece(const std::vector<Knot>& knots, double t, double& pos, double& slope) {
  pos = position_at(knots, t);
  slope = 0;
  if (t < knots.front().t_s || t >= knots.back().t_s) return;
  std::size_t lo = 0, hi = knots.size() - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (knots[mid].t_s <= t ? lo : hi) = mid;
  }
  const double dt = knots[hi].t_s - knots[lo].t_s;
  if (dt > 0) slope = (knots[hi].position_m - knots[lo].position_m) / dt;
}

SegmentLaw::SegmentLaw(const DynamicsModel& m, int sub) : paper(m.rig.sag_model == SagModel::paper) {
  const Cables& c = m.rig.cables;
  const double count = c.count;
  const double EA = m.rig.axial_stiffness_N();
  if (paper) {
    k_N_per_m = count * m.rig.paper_stiffness_N_per_m() * sub;
    pretension_N = count * c.pretension_N;
  } else {
    EA_N = count * EA;
    rest_divisor = 1.0 + c.pretension_N / EA;  // cable_law::rest_length_m
    rest_fraction = 1.0 / rest_divisor;
  }
  if (m.options.cable_nodes > 0) strain_damping_N_s = count * m.options.cable_strain_damping_s * EA;
}

double segment_energy_J(const DynamicsModel& m, double D, double dz, double L, int sub) {
  const Cables& c = m.rig.cables;
  if (m.rig.sag_model == SagModel::paper) {
    return c.count * cable_law::paper_energy_J(m.rig.paper_stiffness_N_per_m() * sub, c.pretension_N, cable_law::elongation(D, dz, L));
  }
  const double EA = m.rig.axial_stiffness_N();
  return c.count * cable_law::elastic_energy_J(EA, cable_law::rest_length_m(D, c.pretension_N, EA), L);
}

void build_chain(const DynamicsModel& m, const Layout& lay, const Piece& p, double t, const double* y,
                 const Vec* x_override, std::vector<ChainNode>& chain) {
  chain.clear();
  const double S = m.rig.span_m;
  auto cafe_node = [&](int i) {
    ChainNode c;
    if (x_override) {
      c.x = (*x_override)[i];
      c.xd = 0;
    } else if (lay.compliance) {
      c.x = y[lay.ix(i)];
      c.xd = y[lay.ivx(i)];
    } else {
      c.x = p.xr0[i] + p.vr[i] * (t - p.t0);
      c.xd = p.vr[i];
    }
    c.z = y[lay.iz(i)];
    c.zd = x_override ? 0.0 : y[lay.ivz(i)];
    c.dof = i;
    c.cafe = i;
    return c;
  };
  ChainNode a{0, 0, 0, 0, -1, -1};  // the gap's left end (kept here: reading it back from the chain stalls)
  chain.push_back(a);
  for (int g = 0; g <= lay.n; ++g) {
    const ChainNode b = g < lay.n ? cafe_node(g) : ChainNode{S, 0, 0, 0, -1, -1};
    const std::size_t first = chain.size();
    for (int k = 0; k < lay.N; ++k) {
      const double f = static_cast<double>(k + 1) / (lay.N + 1);
      const int d = lay.n + g * lay.N + k;
      chain.push_back(ChainNode{a.x + f * (b.x - a.x), a.xd + f * (b.xd - a.xd), y[lay.iz(d)],
                                x_override ? 0.0 : y[lay.ivz(d)], d, -1});
    }
    // supports inside the gap, in x order among its cable nodes
    const std::vector<double>& sup = m.rig.supports_m;
    // a support exactly under a CAFE goes into the gap right of it (the 1 cm chord floor
    // holds the CAFE up there, as when it comes from the left)
    for (auto it = std::lower_bound(sup.begin(), sup.end(), a.x); it != sup.end() && *it < b.x; ++it) {
      const double s = *it;
      const auto at = std::find_if(chain.begin() + static_cast<std::ptrdiff_t>(first), chain.end(),
                                   [&](const ChainNode& c) { return c.x > s; });
      chain.insert(at, ChainNode{s, 0, 0, 0, -1, -1});
    }
    chain.push_back(b);
    a = b;
  }
}

namespace {

/// ε̇ of the segment a–b (chord D, length L, from dx, dz), 1/s. Out of line: the compiler
/// would otherwise compute its divisions on every segment, also where it is not needed.
[[gnu::noinline]] double segment_strain_rate(const ChainNode& a, const ChainNode& b, double dx, double dz, double D, double L) {
  const double dxd = b.xd - a.xd, dzd = b.zd - a.zd;
  const double Ldot = (dx * dxd + dz * dzd) / L;
  const double Ddot = (dx >= 0 ? 1.0 : -1.0) * dxd;
  return (Ldot * D - L * Ddot) / (D * D);
}

}  // namespace

void chain_forces(const DynamicsModel& m, const Layout& lay, const SegmentLaw& segment, const std::vector<ChainNode>& chain,
                  const Vec& dT, const Vec& cafe_mass, bool dynamic, Eval& e, Vec* jd, Vec* jl, Vec* ju) {
  // (every entry is written below: each DOF is a member of the chain)
  e.fz.resize(lay.V);
  e.mz.resize(lay.V);
  e.fx.resize(lay.n);
  e.cafe_tension.resize(lay.n);
  const double gn = m.gravity_normal_mps2;
  const double mu_all = m.cable_mass_per_m_kg * m.rig.cables.count;  // kg/m of the bundle
  if (jd) {
    jd->assign(chain.size(), 0.0);
    jl->assign(chain.size(), 0.0);
    ju->assign(chain.size(), 0.0);
  }
  const bool with_strain_rate = dynamic && lay.N > 0;
  const std::size_t segments = chain.size() - 1;
  e.segment_tension_N.resize(segments);
  e.segment_vertical_N.resize(segments);
  e.segment_along_N.resize(segments);
  e.segment_half_mass_kg.resize(segments);
  double* const tension = e.segment_tension_N.data();
  double* const vertical = e.segment_vertical_N.data();
  double* const along = e.segment_along_N.data();
  double* const half_mass = e.segment_half_mass_kg.data();
  const double* const drive_dT = dT.empty() ? nullptr : dT.data();
  int gap = 0;
  double max_tension = 0;
  // Each segment's tension and direction, then each free member's sum over its two segments.
  for (std::size_t s = 0; s < segments; ++s) {
    const ChainNode& a = chain[s];
    const ChainNode& b = chain[s + 1];
    double dx = b.x - a.x;
    if ((a.dof < 0 || b.dof < 0) && std::abs(dx) < kMinPinnedChord_m) dx = dx < 0 ? -kMinPinnedChord_m : kMinPinnedChord_m;
    const double dz = b.z - a.z;
    const double D = std::max(std::abs(dx), kTinyLength_m);
    const double L = std::max(std::sqrt(dx * dx + dz * dz), kTinyLength_m);
    const double strain_rate = with_strain_rate ? segment_strain_rate(a, b, dx, dz, D, L) : 0.0;
    const cable_law::Tension law = segment(D, dz, L, strain_rate);
    const double Tz = std::max(0.0, law.T_N + (drive_dT ? drive_dT[gap] : 0.0));
    const double inv_L = 1.0 / L, ux = dx * inv_L, uz = dz * inv_L;
    tension[s] = Tz;
    vertical[s] = Tz * uz;
    along[s] = law.T_N * ux;
    half_mass[s] = 0.5 * mu_all * D;
    max_tension = std::max(max_tension, Tz);
    if (jd) {
      // ∂(T·uz)/∂z_b = T'·uz² + T·ux²/L
      const double k = law.dT_dL_N_per_m * uz * uz + law.T_N * ux * ux * inv_L;
      if (a.dof >= 0) (*jd)[s] -= k;
      if (b.dof >= 0) (*jd)[s + 1] -= k;
      if (a.dof >= 0 && b.dof >= 0) (*ju)[s] += k, (*jl)[s + 1] += k;
    }
    if (b.cafe >= 0) ++gap;
  }
  e.max_tension = max_tension;
  // (the ends of the chain are pinned: every free member has a segment on each side)
  double* const fz = e.fz.data();
  double* const mz = e.mz.data();
  for (std::size_t k = 1; k < segments; ++k) {
    const ChainNode& c = chain[k];
    if (c.dof < 0) continue;
    double mass = c.cafe >= 0 ? cafe_mass[c.cafe] : 0.0;  // a CAFE's own mass and weight; a cable node's come from its segments
    double f = (c.cafe >= 0 ? -cafe_mass[c.cafe] * gn : 0.0) - vertical[k - 1];
    if (mu_all > 0) {
      const double left = half_mass[k - 1], right = half_mass[k];
      f -= left * gn;
      f += vertical[k];
      f -= right * gn;
      mass += left;
      mass += right;
    } else {
      f += vertical[k];
    }
    fz[c.dof] = f;
    mz[c.dof] = mass;
    if (c.cafe >= 0) {
      e.fx[c.cafe] = -along[k - 1] + along[k];
      e.cafe_tension[c.cafe] = std::max(std::max(0.0, tension[k - 1]), tension[k]);
    }
  }
}

/// Stiffness of the strand holding a CAFE whose clamp point is at a and moves at va
/// (one cable, N/m). A moving strand is pulled by the roller at its downstream end (upper
/// strand: right roller, lower strand: left roller; the loop's other side is held by its
/// pretension), so it is a spring of length S − a (upper) or a (lower); the stationary
/// cable is anchored at both ends: EA/a + EA/(S − a).
double strand_stiffness(const DynamicsModel& m, double a, double va) {
  const double S = m.rig.span_m, lmin = 0.01 * S;
  const double EA = m.drive_EA_N;
  if (va > 0) return EA / std::max(S - a, lmin);
  if (va < 0) return EA / std::max(a, lmin);
  return EA * (1.0 / std::max(a, lmin) + 1.0 / std::max(S - a, lmin));
}

/// Drive strand forces and the tension change they cause per gap.
///
/// Why clamp-ons reach the vertical motion: the strand is one of the load-carrying
/// cables. The force F_j that accelerates CAFE j at clamp-on is carried by the strand
/// from the CAFE to its pulling roller, so the strand's tension rises by F_j over that
/// stretch; a tension change ΔT in a sagged segment changes the vertical force on its end
/// CAFEs by ΔT·sin θ (the equilibrium moves by about −z·ΔT/H). CAFEs clamping on together
/// on one strand add their forces downstream of them, so every CAFE downstream of several
/// simultaneous clamp-ons gets the sum of their kicks; staggered clamp-ons let each ring
/// down first. This is the paper's observation (more vibration, mostly in z, with more
/// CAFEs clamped on at once).
void drive_forces(const DynamicsModel& m, const Layout& lay, const Piece& p, double t, const double* y, Eval& e) {
  e.fdrive.assign(lay.n, 0.0);
  e.dT.clear();
  if (!lay.compliance) return;
  const double S = m.rig.span_m;
  for (int i = 0; i < lay.n; ++i) {
    const double a = p.a0[i] + p.va[i] * (t - p.t0);
    const double kd = strand_stiffness(m, a, p.va[i]);
    const double cd = 2.0 * m.options.drive_damping_ratio * std::sqrt(kd * p.mass[i]);
    e.fdrive[i] = kd * (a - y[lay.ix(i)]) + cd * (p.va[i] - y[lay.ivx(i)]);
  }
  if (!m.options.drive_tension_coupling) return;
  // Gap g lies right of CAFEs 0..g−1 and left of CAFEs g..n−1.
  //  upper strand (pulled at the right end): +F_j in every gap right of j;
  //  lower strand (pulled at the left end): −F_j in every gap left of j;
  //  stationary cable (anchored at both ends): −F_j·(S − a_j)/S left of j, +F_j·a_j/S right.
  e.dT.assign(lay.n + 1, 0.0);
  double right = 0;  // contributions of CAFEs g..n−1 to gap g
  for (int j = 0; j < lay.n; ++j) {
    const double a = p.a0[j] + p.va[j] * (t - p.t0);
    if (p.va[j] < 0) right -= e.fdrive[j];
    else if (p.va[j] == 0) right -= e.fdrive[j] * (S - a) / S;
  }
  double left = 0;  // contributions of CAFEs 0..g−1 to gap g
  for (int g = 0; g <= lay.n; ++g) {
    e.dT[g] = left + right;
    if (g < lay.n) {
      const double a = p.a0[g] + p.va[g] * (t - p.t0);
      if (p.va[g] > 0) left += e.fdrive[g];
      else if (p.va[g] < 0) right += e.fdrive[g];
      else left += e.fdrive[g] * a / S, right += e.fdrive[g] * (S - a) / S;
    }
  }
}

void System::evaluate(const double* y, double t) const {
  drive_forces(*model, lay, *piece, t, y, eval);
  build_chain(*model, lay, *piece, t, y, nullptr, eval.chain);
  chain_forces(*model, lay, law, eval.chain, eval.dT, piece->mass, true, eval);
  evaluated_y.assign(y, y + lay.size);
  evaluated_t = t;
}

void System::evaluate_once(const double* y, double t) const {
  if (t == evaluated_t && evaluated_y.size() == static_cast<std::size_t>(lay.size) &&
      std::equal(evaluated_y.begin(), evaluated_y.end(), y)) {
    return;
  }
  evaluate(y, t);
}


void System::operator()(const double* y, double* dy, double t) const {
  ++*evaluations;
  evaluate(y, t);
  const double c = model->damping_N_s_per_m;
  for (int d = 0; d < lay.V; ++d) {
    double f = eval.fz[d];
    if (d < lay.n) f -= c * y[lay.ivz(d)];
    dy[lay.iz(d)] = y[lay.ivz(d)];
    dy[lay.ivz(d)] = f / eval.mz[d];
  }
  if (lay.compliance) {
    for (int i = 0; i < lay.n; ++i) {
      const double mi = piece->mass[i];
      dy[lay.ix(i)] = y[lay.ivx(i)];
      dy[lay.ivx(i)] = (eval.fdrive[i] + eval.fx[i]) / mi - model->gravity_along_mps2;
    }
  }
}

Vec masses_at(const DynamicsModel& m, double t) {
  Vec out(m.cafes.size());
  for (std::size_t i = 0; i < m.cafes.size(); ++i) out[i] = cafe_mass_kg(m, static_cast<int>(i), t);
  return out;
}

DynamicsState unpack(const Layout& lay, const Piece& p, double t, const Vec& y) {
  DynamicsState s;
  s.t_s = t;
  s.z_m.assign(y.begin(), y.begin() + lay.n);
  s.zdot_mps.assign(y.begin() + lay.V, y.begin() + lay.V + lay.n);
  s.node_z_m.assign(y.begin() + lay.n, y.begin() + lay.V);
  s.node_zdot_mps.assign(y.begin() + lay.V + lay.n, y.begin() + 2 * lay.V);
  s.x_m.resize(lay.n);
  s.xdot_mps.resize(lay.n);
  for (int i = 0; i < lay.n; ++i) {
    if (lay.compliance) {
      s.x_m[i] = y[lay.ix(i)];
      s.xdot_mps[i] = y[lay.ivx(i)];
    } else {
      s.x_m[i] = p.xr0[i] + p.vr[i] * (t - p.t0);
      s.xdot_mps[i] = p.vr[i];
    }
  }
  if (lay.compliance) {
    s.clamp_point_m.resize(lay.n);
    s.clamp_point_mps.resize(lay.n);
    for (int i = 0; i < lay.n; ++i) {
      s.clamp_point_m[i] = p.a0[i] + p.va[i] * (t - p.t0);
      s.clamp_point_mps[i] = p.va[i];
    }
  }
  return s;
}

Vec pack(const Layout& lay, const DynamicsState& s) {
  Vec y(lay.size, 0.0);
  for (int i = 0; i < lay.n; ++i) {
    y[lay.iz(i)] = s.z_m[i];
    y[lay.ivz(i)] = s.zdot_mps.empty() ? 0.0 : s.zdot_mps[i];
  }
  for (int k = 0; k < lay.M; ++k) {
    y[lay.iz(lay.n + k)] = s.node_z_m[k];
    y[lay.ivz(lay.n + k)] = s.node_zdot_mps.empty() ? 0.0 : s.node_zdot_mps[k];
  }
  if (lay.compliance) {
    for (int i = 0; i < lay.n; ++i) {
      y[lay.ix(i)] = s.x_m[i];
      y[lay.ivx(i)] = s.xdot_mps[i];
    }
  }
  return y;
}

Piece piece_from_state(const DynamicsModel& m, int first, int count, double x0_m, double t0, double t1) {
  Piece p;
  p.t0 = t0;
  p.xr0.resize(count);
  p.vr.resize(count);
  p.mass.resize(count);
  const double tm = 0.5 * (t0 + t1);
  for (int k = 0; k < count; ++k) {
    const int i = first + k;
    double pos, slope;
    trajectory_piece(m.cafes[i].trajectory, tm, pos, slope);
    p.vr[k] = slope;
    p.xr0[k] = position_at(m.cafes[i].trajectory, t0) - x0_m;
    p.mass[k] = cafe_mass_kg(m, i, tm);
  }
  return p;
}

}  // namespace cafes::dynamics_detail
