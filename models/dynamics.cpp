#include "cafes/models/dynamics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <boost/numeric/odeint.hpp>

#include "cafes/core/error.hpp"
#include "cafes/models/clamp_force.hpp"

namespace cafes {

namespace {

namespace odeint = boost::numeric::odeint;
using Vec = std::vector<double>;

constexpr double kTinyLength_m = 1e-12;
/// Shortest chord of a segment ending at an anchor or a support, m. A CAFE on (or within
/// a centimetre of) a support rides over it: its body is far longer than this, so the cable
/// there is held by the support either way; the floor keeps the segment's vertical
/// stiffness T/D finite (ω ≲ √(T/(m·1 cm))) instead of diverging as D → 0.
constexpr double kMinPinnedChord_m = 0.01;

/// Where each block of the ODE state lives. Vertical DOFs d = 0..V−1: CAFEs first
/// (d = i), then cable nodes (d = n + g·N + k). State: z[d] at d, ż[d] at V + d; with
/// drive compliance x_i at 2V + i and ẋ_i at 2V + n + i.
struct Layout {
  int n = 0;       // CAFEs
  int N = 0;       // nodes per gap
  int M = 0;       // all cable nodes = (n + 1)·N
  int V = 0;       // vertical DOFs = n + M
  bool compliance = false;
  int size = 0;
  int iz(int d) const { return d; }
  int ivz(int d) const { return V + d; }
  int ix(int i) const { return 2 * V + i; }
  int ivx(int i) const { return 2 * V + n + i; }
};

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

/// Slope (m/s) and position of a piecewise-linear trajectory on the piece containing t.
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

/// The parameters of one integration piece (between two restart times): every input of
/// the right-hand side that is smooth (affine or constant) inside the piece.
struct Piece {
  double t0 = 0;
  Vec xr0, vr;      // nominal x_i(t) = xr0 + vr·(t − t0), m, m/s
  Vec mass;         // body + payload, kg
  Vec a0, va;       // drive compliance: clamp point a_i(t) = a0 + va·(t − t0)
};

/// One member of the chain of nodes along the line at an instant.
struct ChainNode {
  double x, xd, z, zd;
  int dof;      // vertical DOF, −1 = pinned (anchor, support)
  int cafe;     // CAFE index or −1
};

/// Output of one force evaluation.
struct Eval {
  Vec fz;            // vertical force per DOF, N
  Vec mz;            // vertical mass per DOF, kg
  Vec fx;            // horizontal force from the load cables per CAFE (base tension), N
  Vec fdrive;        // strand force per CAFE (drive compliance), N
  Vec cafe_tension;  // max tension of segments touching each CAFE, N
  double max_tension = 0;
  std::vector<ChainNode> chain;
  Vec dT;            // drive tension change per gap, N
};

struct SegmentLaw {
  double T;       // tension (base, without drive coupling), N
  double dTdL;    // ∂T/∂L (static, no damping), N/m
};

/// Tension of one segment (total over the cables). `sub` = how many sub-segments the
/// gap is cut into (the paper's k belongs to a whole gap).
SegmentLaw segment_law(const DynamicsModel& m, double D, double L, double strain_rate, int sub) {
  const Cables& c = m.rig.cables;
  const double count = c.count;
  SegmentLaw s{0, 0};
  if (m.rig.sag_model == SagModel::paper) {
    const double k = m.rig.paper_stiffness_N_per_m() * sub;
    const double stretch = L - D;
    s.T = count * (c.pretension_N + (stretch > 0 ? k * stretch : 0.0));
    s.dTdL = stretch > 0 ? count * k : 0.0;
  } else {
    const double EA = m.rig.axial_stiffness_N();
    const double eps_pre = c.pretension_N / EA;
    const double strain = L * (1 + eps_pre) / D - 1;
    s.T = strain > 0 ? count * EA * strain : 0.0;
    s.dTdL = strain > 0 ? count * EA * (1 + eps_pre) / D : 0.0;
  }
  if (m.options.cable_nodes > 0 && strain_rate != 0) {
    s.T += count * m.options.cable_strain_damping_s * m.rig.axial_stiffness_N() * strain_rate;
  }
  s.T = std::max(0.0, s.T);
  return s;
}

/// Builds the chain (anchors, supports, CAFEs, cable nodes in x order) from a state.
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
  ChainNode left{0, 0, 0, 0, -1, -1};
  chain.push_back(left);
  for (int g = 0; g <= lay.n; ++g) {
    const ChainNode a = chain.back();
    const ChainNode b = g < lay.n ? cafe_node(g) : ChainNode{S, 0, 0, 0, -1, -1};
    if (lay.N > 0) {
      for (int k = 0; k < lay.N; ++k) {
        const double f = static_cast<double>(k + 1) / (lay.N + 1);
        const int d = lay.n + g * lay.N + k;
        chain.push_back(ChainNode{a.x + f * (b.x - a.x), a.xd + f * (b.xd - a.xd), y[lay.iz(d)],
                                  x_override ? 0.0 : y[lay.ivz(d)], d, -1});
      }
    } else {
      for (double s : m.rig.supports_m) {
        if (s > a.x && s < b.x) chain.push_back(ChainNode{s, 0, 0, 0, -1, -1});
      }
    }
    chain.push_back(b);
  }
}

/// Forces on every DOF. `dT` per gap (drive coupling) may be empty. Jacobian optional
/// (static solver): tridiagonal in chain order, diag/lower/upper per chain member.
void chain_forces(const DynamicsModel& m, const Layout& lay, const std::vector<ChainNode>& chain, const Vec& dT,
                  const Vec& cafe_mass, bool dynamic, Eval& e, Vec* jd = nullptr, Vec* jl = nullptr,
                  Vec* ju = nullptr) {
  e.fz.assign(lay.V, 0.0);
  e.mz.assign(lay.V, 0.0);
  e.fx.assign(lay.n, 0.0);
  e.cafe_tension.assign(lay.n, 0.0);
  e.max_tension = 0;
  const double gn = m.gravity_normal_mps2;
  const double mu_all = m.cable_mass_per_m_kg * m.rig.cables.count;  // kg/m of the bundle
  const int sub = lay.N > 0 ? lay.N + 1 : 1;
  for (int i = 0; i < lay.n; ++i) {
    e.mz[i] = cafe_mass[i];
    e.fz[i] = -cafe_mass[i] * gn;
  }
  if (jd) {
    jd->assign(chain.size(), 0.0);
    jl->assign(chain.size(), 0.0);
    ju->assign(chain.size(), 0.0);
  }
  int gap = 0;
  for (std::size_t s = 0; s + 1 < chain.size(); ++s) {
    const ChainNode& a = chain[s];
    const ChainNode& b = chain[s + 1];
    double dx = b.x - a.x;
    if ((a.dof < 0 || b.dof < 0) && std::abs(dx) < kMinPinnedChord_m) dx = dx < 0 ? -kMinPinnedChord_m : kMinPinnedChord_m;
    const double dz = b.z - a.z;
    const double D = std::max(std::abs(dx), kTinyLength_m);
    const double L = std::max(std::sqrt(dx * dx + dz * dz), kTinyLength_m);
    double strain_rate = 0;
    if (dynamic && lay.N > 0) {
      const double dxd = b.xd - a.xd, dzd = b.zd - a.zd;
      const double Ldot = (dx * dxd + dz * dzd) / L;
      const double Ddot = (dx >= 0 ? 1.0 : -1.0) * dxd;
      strain_rate = (Ldot * D - L * Ddot) / (D * D);
    }
    const SegmentLaw law = segment_law(m, D, L, strain_rate, sub);
    const double Tz = std::max(0.0, law.T + (dT.empty() ? 0.0 : dT[gap]));
    const double ux = dx / L, uz = dz / L;
    if (a.dof >= 0) e.fz[a.dof] += Tz * uz;
    if (b.dof >= 0) e.fz[b.dof] -= Tz * uz;
    if (a.cafe >= 0) e.fx[a.cafe] += law.T * ux;
    if (b.cafe >= 0) e.fx[b.cafe] -= law.T * ux;
    if (mu_all > 0) {
      const double half = 0.5 * mu_all * D;
      if (a.dof >= 0) e.mz[a.dof] += half, e.fz[a.dof] -= half * gn;
      if (b.dof >= 0) e.mz[b.dof] += half, e.fz[b.dof] -= half * gn;
    }
    e.max_tension = std::max(e.max_tension, Tz);
    if (a.cafe >= 0) e.cafe_tension[a.cafe] = std::max(e.cafe_tension[a.cafe], Tz);
    if (b.cafe >= 0) e.cafe_tension[b.cafe] = std::max(e.cafe_tension[b.cafe], Tz);
    if (jd) {
      // ∂(T·uz)/∂z_b = T'·uz² + T·ux²/L
      const double k = law.dTdL * uz * uz + law.T * ux * ux / L;
      if (a.dof >= 0) (*jd)[s] -= k;
      if (b.dof >= 0) (*jd)[s + 1] -= k;
      if (a.dof >= 0 && b.dof >= 0) (*ju)[s] += k, (*jl)[s + 1] += k;
    }
    if (b.cafe >= 0) ++gap;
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

/// The ODE right-hand side for Odeint.
struct System {
  const DynamicsModel* model;
  Layout lay;
  const Piece* piece;
  mutable Eval eval;
  long long* evaluations;  // shared: Odeint copies the system

  void evaluate(const Vec& y, double t) const {
    drive_forces(*model, lay, *piece, t, y.data(), eval);
    build_chain(*model, lay, *piece, t, y.data(), nullptr, eval.chain);
    chain_forces(*model, lay, eval.chain, eval.dT, piece->mass, true, eval);
  }

  void operator()(const Vec& y, Vec& dy, double t) const {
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
};

Vec masses_at(const DynamicsModel& m, double t) {
  Vec out(m.cafes.size());
  for (std::size_t i = 0; i < m.cafes.size(); ++i) out[i] = cafe_mass_kg(m, static_cast<int>(i), t);
  return out;
}

/// Newton on the vertical force balance; returns z per vertical DOF.
Vec solve_static(const DynamicsModel& m, const Layout& lay, const Vec& x, const Vec& mass, Vec z0) {
  Vec y(std::max(lay.size, 2 * lay.V), 0.0);
  for (int d = 0; d < lay.V; ++d) y[lay.iz(d)] = z0.empty() ? 0.0 : z0[d];
  Piece dummy;
  std::vector<ChainNode> chain;
  Eval e;
  Vec jd, jl, ju, r, cp, dp;
  const Vec noT;
  for (int it = 0; it < 100; ++it) {
    build_chain(m, lay, dummy, 0.0, y.data(), &x, chain);
    chain_forces(m, lay, chain, noT, mass, false, e, &jd, &jl, &ju);
    // Solve J·Δ = −R over chain members (pinned members: identity, Δ = 0).
    const std::size_t K = chain.size();
    r.assign(K, 0.0);
    for (std::size_t s = 0; s < K; ++s) {
      if (chain[s].dof >= 0) {
        r[s] = -e.fz[chain[s].dof];
      } else {
        jd[s] = 1, jl[s] = 0, ju[s] = 0, r[s] = 0;
      }
    }
    // Thomas algorithm.
    cp.assign(K, 0.0);
    dp.assign(K, 0.0);
    cp[0] = ju[0] / jd[0];
    dp[0] = r[0] / jd[0];
    for (std::size_t s = 1; s < K; ++s) {
      const double den = jd[s] - jl[s] * cp[s - 1];
      cp[s] = ju[s] / den;
      dp[s] = (r[s] - jl[s] * dp[s - 1]) / den;
    }
    for (std::size_t s = K - 1; s-- > 0;) dp[s] -= cp[s] * dp[s + 1];
    double step = 0, scale = 0;
    for (std::size_t s = 0; s < K; ++s) {
      if (chain[s].dof < 0) continue;
      y[lay.iz(chain[s].dof)] += dp[s];
      step = std::max(step, std::abs(dp[s]));
      scale = std::max(scale, std::abs(y[lay.iz(chain[s].dof)]));
    }
    if (step <= 1e-15 + 1e-13 * scale) break;
  }
  return Vec(y.begin(), y.begin() + lay.V);
}

DynamicsState unpack(const DynamicsModel& m, const Layout& lay, const Piece& p, double t, const Vec& y) {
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
  (void)m;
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

Piece piece_from_state(const DynamicsModel& m, const Layout& lay, double t0, double t1) {
  Piece p;
  p.t0 = t0;
  p.xr0.resize(lay.n);
  p.vr.resize(lay.n);
  const double tm = 0.5 * (t0 + t1);
  for (int i = 0; i < lay.n; ++i) {
    double pos, slope;
    trajectory_piece(m.cafes[i].trajectory, tm, pos, slope);
    p.vr[i] = slope;
    p.xr0[i] = position_at(m.cafes[i].trajectory, t0);
  }
  p.mass = masses_at(m, tm);
  return p;
}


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

double nominal_position_m(const DynamicsModel& model, int cafe, double t_s) {
  return position_at(model.cafes.at(cafe).trajectory, t_s);
}

double cafe_mass_kg(const DynamicsModel& model, int cafe, double t_s) {
  const CafeMotion& c = model.cafes.at(cafe);
  double m = c.mass_kg;
  for (const PayloadInterval& p : c.payloads) {
    if (t_s >= p.start_s && t_s < p.end_s) m += p.mass_kg;
  }
  return m;
}

DynamicsModel make_dynamics_model(const Rig& rig, std::vector<CafeMotion> cafes, const DynamicsOptions& options) {
  DynamicsModel m;
  m.rig = rig;
  m.options = options;
  const double S = rig.span_m;
  CAFES_REQUIRE(S > 0, "span_m = " << S);
  CAFES_REQUIRE(options.cable_nodes >= 0 && options.cable_nodes <= 1000, "cable_nodes = " << options.cable_nodes);
  CAFES_REQUIRE(options.abs_tol > 0 && options.rel_tol >= 0, "tolerances " << options.abs_tol << ", " << options.rel_tol);
  CAFES_REQUIRE(options.drive_damping_ratio >= 0, "drive_damping_ratio = " << options.drive_damping_ratio);
  CAFES_REQUIRE(options.cable_strain_damping_s >= 0, "cable_strain_damping_s = " << options.cable_strain_damping_s);
  m.damping_N_s_per_m = options.damping_N_s_per_m.value_or(rig.damping_N_s_per_m);
  CAFES_REQUIRE(m.damping_N_s_per_m >= 0, "damping = " << m.damping_N_s_per_m);
  const double mu = options.cable_mass_per_m_kg.value_or(rig.cables.mass_per_m_kg);
  CAFES_REQUIRE(mu >= 0, "cable mass per m = " << mu);
  if (options.cable_nodes > 0) {
    CAFES_REQUIRE(mu > 0, "lumped cable nodes need a cable mass per metre > 0");
    CAFES_REQUIRE(rig.supports_m.empty(), "lumped cable nodes are not supported with intermediate supports");
  }
  m.self_weight = mu > 0 && (options.cable_nodes > 0 || rig.sag_model == SagModel::elastic);
  m.cable_mass_per_m_kg = m.self_weight ? mu : 0.0;
  m.gravity_normal_mps2 = kGravity_mps2 * std::cos(rig.incline_rad);
  m.gravity_along_mps2 = kGravity_mps2 * std::sin(rig.incline_rad);
  m.drive_EA_N = options.drive_EA_N.value_or(rig.axial_stiffness_N());
  CAFES_REQUIRE(m.drive_EA_N > 0, "drive EA = " << m.drive_EA_N);

  std::vector<double> bp;
  for (std::size_t i = 0; i < cafes.size(); ++i) {
    const CafeMotion& c = cafes[i];
    CAFES_REQUIRE(c.mass_kg > 0, "CAFE " << c.id << " mass " << c.mass_kg);
    CAFES_REQUIRE(!c.trajectory.empty(), "CAFE " << c.id << " has no trajectory");
    for (std::size_t k = 0; k < c.trajectory.size(); ++k) {
      const Knot& kn = c.trajectory[k];
      CAFES_REQUIRE(std::isfinite(kn.t_s) && kn.t_s >= 0, "CAFE " << c.id << " knot time " << kn.t_s);
      CAFES_REQUIRE(kn.position_m > 0 && kn.position_m < S,
                    "CAFE " << c.id << " knot position " << kn.position_m << " outside (0, " << S << ")");
      if (k > 0) {
        const Knot& pk = c.trajectory[k - 1];
        CAFES_REQUIRE(kn.t_s >= pk.t_s, "CAFE " << c.id << " knots not sorted at " << kn.t_s);
        CAFES_REQUIRE(kn.t_s > pk.t_s || std::abs(kn.position_m - pk.position_m) < 1e-9,
                      "CAFE " << c.id << " trajectory jumps at t = " << kn.t_s);
      }
      bp.push_back(kn.t_s);
    }
    for (const PayloadInterval& p : c.payloads) {
      CAFES_REQUIRE(p.mass_kg >= 0 && p.end_s >= p.start_s && p.start_s >= 0,
                    "CAFE " << c.id << " payload " << p.mass_kg << " kg over [" << p.start_s << ", " << p.end_s << "]");
      bp.push_back(p.start_s);
      bp.push_back(p.end_s);
    }
    if (i > 0) {
      CAFES_REQUIRE(c.trajectory.front().position_m > cafes[i - 1].trajectory.front().position_m,
                    "CAFEs not sorted left to right at " << c.id);
    }
  }
  std::sort(bp.begin(), bp.end());
  for (double t : bp) {
    if (t <= 1e-12) continue;
    if (m.breakpoints_s.empty() || t - m.breakpoints_s.back() > 1e-9) m.breakpoints_s.push_back(t);
  }
  m.last_motion_s = m.breakpoints_s.empty() ? 0.0 : m.breakpoints_s.back();

  // Clamp events: every change of the trajectory's slope.
  const double vtol = 1e-9;
  for (std::size_t i = 0; i < cafes.size(); ++i) {
    const auto& kn = cafes[i].trajectory;
    double prev = 0;
    for (std::size_t k = 0; k < kn.size(); ++k) {
      double next = 0;
      // slope of the first non-degenerate segment starting at knot k
      std::size_t j = k + 1;
      while (j < kn.size() && kn[j].t_s <= kn[k].t_s) ++j;
      if (j < kn.size()) next = (kn[j].position_m - kn[k].position_m) / (kn[j].t_s - kn[k].t_s);
      if (k + 1 < kn.size() && kn[k + 1].t_s <= kn[k].t_s) continue;  // degenerate knot
      if (std::abs(next - prev) > vtol) {
        ClampEvent e;
        e.t_s = kn[k].t_s;
        e.cafe = static_cast<int>(i);
        e.clamp = next > vtol ? ClampState::upper : next < -vtol ? ClampState::lower : ClampState::stationary;
        m.events.push_back(e);
      }
      prev = next;
    }
  }
  std::stable_sort(m.events.begin(), m.events.end(), [](const ClampEvent& a, const ClampEvent& b) {
    return a.t_s < b.t_s || (a.t_s == b.t_s && a.cafe < b.cafe);
  });
  m.cafes = std::move(cafes);
  return m;
}

DynamicsState static_equilibrium(const DynamicsModel& model, const std::vector<double>& x_m, double t_s) {
  const Layout lay = layout_of(model);
  CAFES_REQUIRE(static_cast<int>(x_m.size()) == lay.n, "positions " << x_m.size() << " for " << lay.n << " CAFEs");
  const Vec z = solve_static(model, lay, x_m, masses_at(model, t_s), {});
  DynamicsState s;
  s.t_s = t_s;
  s.z_m.assign(z.begin(), z.begin() + lay.n);
  s.zdot_mps.assign(lay.n, 0.0);
  s.node_z_m.assign(z.begin() + lay.n, z.end());
  s.node_zdot_mps.assign(lay.M, 0.0);
  s.x_m = x_m;
  s.xdot_mps.assign(lay.n, 0.0);
  if (lay.compliance) {
    s.clamp_point_m = x_m;
    s.clamp_point_mps.assign(lay.n, 0.0);
  }
  return s;
}

double mechanical_energy_J(const DynamicsModel& model, const DynamicsState& state) {
  const Layout lay = layout_of(model);
  const Vec mass = masses_at(model, state.t_s);
  Piece p;
  p.t0 = state.t_s;
  p.xr0 = state.x_m;
  p.vr.assign(lay.n, 0.0);
  p.mass = mass;
  if (lay.compliance) {
    p.a0 = state.clamp_point_m;
    p.va = state.clamp_point_mps;
  }
  Vec y = pack(lay, state);
  std::vector<ChainNode> chain;
  build_chain(model, lay, p, state.t_s, y.data(), nullptr, chain);
  Eval e;
  chain_forces(model, lay, chain, {}, mass, false, e);
  double E = 0;
  for (int d = 0; d < lay.V; ++d) {
    const double zd = y[lay.ivz(d)];
    E += 0.5 * e.mz[d] * zd * zd + e.mz[d] * model.gravity_normal_mps2 * y[lay.iz(d)];
  }
  const Cables& c = model.rig.cables;
  const int sub = lay.N > 0 ? lay.N + 1 : 1;
  for (std::size_t s = 0; s + 1 < chain.size(); ++s) {
    double dx = chain[s + 1].x - chain[s].x;
    if ((chain[s].dof < 0 || chain[s + 1].dof < 0) && std::abs(dx) < kMinPinnedChord_m) {
      dx = dx < 0 ? -kMinPinnedChord_m : kMinPinnedChord_m;
    }
    const double dz = chain[s + 1].z - chain[s].z;
    const double D = std::max(std::abs(dx), kTinyLength_m);
    const double L = std::sqrt(dx * dx + dz * dz);
    if (model.rig.sag_model == SagModel::paper) {
      const double k = model.rig.paper_stiffness_N_per_m() * sub;
      const double st = std::max(0.0, L - D);
      E += c.count * (c.pretension_N * (L - D) + 0.5 * k * st * st);
    } else {
      const double EA = model.rig.axial_stiffness_N();
      const double L0 = D / (1 + c.pretension_N / EA);
      const double st = std::max(0.0, L - L0);
      E += c.count * 0.5 * EA / L0 * st * st;
    }
  }
  if (lay.compliance) {
    for (int i = 0; i < lay.n; ++i) {
      const double a = state.clamp_point_m[i];
      const double u = a - state.x_m[i];
      E += 0.5 * mass[i] * state.xdot_mps[i] * state.xdot_mps[i] + 0.5 * strand_stiffness(model, a, state.clamp_point_mps[i]) * u * u +
           mass[i] * model.gravity_along_mps2 * state.x_m[i];
    }
  }
  return E;
}

std::vector<double> cafe_peak_segment_tension_N(const DynamicsModel& model, const DynamicsState& state) {
  const Layout lay = layout_of(model);
  Piece p;
  p.t0 = state.t_s;
  p.xr0 = state.x_m;
  p.vr = state.xdot_mps;
  p.mass = masses_at(model, state.t_s);
  if (lay.compliance) {
    p.a0 = state.clamp_point_m;
    p.va = state.clamp_point_mps;
  }
  const Vec y = pack(lay, state);
  Eval e;
  drive_forces(model, lay, p, state.t_s, y.data(), e);
  build_chain(model, lay, p, state.t_s, y.data(), nullptr, e.chain);
  chain_forces(model, lay, e.chain, e.dT, p.mass, true, e);
  return e.cafe_tension;
}

SimulationResult simulate(const DynamicsModel& model, const SimulationSettings& settings) {
  const auto wall0 = std::chrono::steady_clock::now();
  CAFES_REQUIRE(settings.dt_s > 0 && std::isfinite(settings.dt_s), "dt_s = " << settings.dt_s);
  CAFES_REQUIRE(settings.tail_s >= 0, "tail_s = " << settings.tail_s);
  const Layout lay = layout_of(model);
  const int n = lay.n;
  const double t_end = settings.t_end_s.value_or(model.last_motion_s + settings.tail_s);
  CAFES_REQUIRE(t_end > 0 && std::isfinite(t_end), "t_end_s = " << t_end);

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
  auto stepper = odeint::make_dense_output(model.options.abs_tol, model.options.rel_tol,
                                           odeint::runge_kutta_dopri5<Vec>());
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
  std::vector<double> ref_t;
  std::vector<Vec> ref_z;
  Vec zref(n), dev(n);
  Vec work(lay.size);
  const auto static_ref = [&](double t) {
    std::size_t k = 0;
    while (k + 1 < ref_t.size() && ref_t[k + 1] < t) ++k;
    if (k + 1 >= ref_t.size()) {
      for (int i = 0; i < n; ++i) zref[i] = ref_z[k][i];
      return;
    }
    const double w = std::clamp((t - ref_t[k]) / (ref_t[k + 1] - ref_t[k]), 0.0, 1.0);
    for (int i = 0; i < n; ++i) zref[i] = ref_z[k][i] + w * (ref_z[k + 1][i] - ref_z[k][i]);
  };

  // Output sample times: k·dt below t_end, then t_end itself.
  std::vector<double> samples;
  for (long long k = 0;; ++k) {
    const double t = static_cast<double>(k) * settings.dt_s;
    if (t >= t_end - 1e-9 * settings.dt_s) break;
    samples.push_back(t);
  }
  samples.push_back(t_end);
  std::size_t next_sample = 0;

  const auto probe = [&](double t, const Vec& yy, bool is_sample) {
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
      cd.peak_tension_N = std::max(cd.peak_tension_N, sys.eval.cafe_tension[i]);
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
    res.peak_tension_N = std::max(res.peak_tension_N, sys.eval.max_tension);
    for (SettleTracker& tr : trackers) tr.add(t, dev[res.events[tr.event].cafe]);
    if (is_sample) {
      if (settings.record_series) {
        res.t_s.push_back(t);
        res.max_tension_N.push_back(sys.eval.max_tension);
      }
      if (settings.record_states) res.states.push_back(unpack(model, lay, piece, t, yy));
    }
  };

  std::vector<std::pair<double, bool>> probes;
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
    const int J = std::max(1, static_cast<int>(std::ceil((t1 - t0) / 0.02)));
    ref_t.resize(J + 1);
    ref_z.resize(J + 1);
    Vec xs(n);
    Vec zprev;
    for (int j = 0; j <= J; ++j) {
      const double t = t0 + (t1 - t0) * j / J;
      for (int i = 0; i < n; ++i) xs[i] = piece.xr0[i] + piece.vr[i] * (t - t0);
      ref_t[j] = t;
      zprev = solve_static(model, lay, xs, piece.mass, zprev);
      ref_z[j].assign(zprev.begin(), zprev.begin() + n);
    }
    if (pc == 0) {
      probe(0.0, y, true);
      next_sample = 1;
    }
    stepper.initialize(y, t0, std::min(h, t1 - t0));
    ++res.restarts;
    while (stepper.current_time() < t1 - 1e-12) {
      const auto [ta, tb] = stepper.do_step(sys);
      ++res.steps;
      const double te = std::min(tb, t1);
      probes.clear();
      const double mid = 0.5 * (ta + te);
      if (mid > ta) probes.emplace_back(mid, false);
      bool end_is_sample = false;
      while (next_sample < samples.size() && samples[next_sample] <= te + 1e-12) {
        if (samples[next_sample] >= te - 1e-12) {
          end_is_sample = true;
        } else {
          probes.emplace_back(samples[next_sample], true);
        }
        ++next_sample;
      }
      probes.emplace_back(te, end_is_sample);
      std::sort(probes.begin(), probes.end());
      for (const auto& [t, is_sample] : probes) {
        if (t >= tb) {
          work = stepper.current_state();
        } else {
          stepper.calc_state(t, work);
        }
        probe(t, work, is_sample);
      }
    }
    h = stepper.current_time_step();
    if (stepper.current_time() > t1) {
      stepper.calc_state(t1, y);
    } else {
      y = stepper.current_state();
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
