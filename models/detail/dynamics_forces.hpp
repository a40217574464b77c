#pragma once
/// The force model of the dynamics (models/dynamics.hpp): the state layout, the chain of
/// nodes along the line, segment tensions (models/detail/cable_law.hpp), the drive
/// strands, the right-hand side handed to Odeint, and the static solve of the vertical
/// force balance. Shared by models/dynamics*.cpp; not a public API.
#include <algorithm>
#include <vector>

#include "cafes/models/dynamics.hpp"
#include "cafes/models/detail/cable_law.hpp"

namespace cafes::dynamics_detail {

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
  int sub() const { return N > 0 ? N + 1 : 1; }  // segments per gap
  int iz(int d) const { return d; }
  int ivz(int d) const { return V + d; }
  int ix(int i) const { return 2 * V + i; }
  int ivx(int i) const { return 2 * V + n + i; }
};

Layout layout_of(const DynamicsModel& m);

/// Slope (m/s) and position of a piecewise-linear trajectory on the piece containing t.
void trajectory_piece(const std::vector<Knot>& knots, double t, double& pos, double& slope);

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
  // per segment s (chain[s]–chain[s + 1]): T, T·uz and T·ux, N; half its cable mass, kg
  Vec segment_tension_N, segment_vertical_N, segment_along_N, segment_half_mass_kg;
};

/// The rig's cable law with its constants worked out once (totals over the cables): the
/// tension of one segment of chord D, rise dz and length L (m), plus Kelvin–Voigt
/// strain-rate damping with cable nodes. `sub` = how many sub-segments the gap is cut into
/// (the paper's k belongs to a whole gap).
struct SegmentLaw {
  SegmentLaw(const DynamicsModel& m, int sub);
  cable_law::Tension operator()(double D, double dz, double L, double strain_rate) const {
    cable_law::Tension s;
    if (paper) {
      s = cable_law::paper(k_N_per_m, pretension_N, cable_law::elongation(D, dz, L));
    } else {  // cable_law::elastic with one division: EA/L₀ = EA·(1 + T_pre/EA)/D
      const double stiffness = EA_N * rest_divisor / D, ext = L - D * rest_fraction;
      if (ext > 0) s = {stiffness * ext, stiffness};
    }
    if (strain_rate != 0) s.T_N += strain_damping_N_s * strain_rate;
    s.T_N = std::max(0.0, s.T_N);
    return s;
  }
  bool paper;
  double k_N_per_m = 0, pretension_N = 0, EA_N = 0;
  double rest_divisor = 1;        ///< elastic: chord / rest length = 1 + T_pre/EA (one cable)
  double rest_fraction = 1;       ///< elastic: rest length / chord
  double strain_damping_N_s = 0;  ///< count·τ·EA with cable nodes, else 0
};
/// Elastic energy of one segment (total over the cables), J; static part of SegmentLaw.
double segment_energy_J(const DynamicsModel& m, double D, double dz, double L, int sub);

/// Builds the chain (anchors, supports, CAFEs, cable nodes in x order) from a state;
/// `x_override` gives the CAFEs' x (static solves), else the piece or the state does.
void build_chain(const DynamicsModel& m, const Layout& lay, const Piece& p, double t, const double* y,
                 const Vec* x_override, std::vector<ChainNode>& chain);
/// Forces on every DOF; `law` = SegmentLaw(m, lay.sub()). `dT` per gap (drive coupling)
/// may be empty. Jacobian optional (static solver): tridiagonal in chain order,
/// diag/lower/upper per chain member.
void chain_forces(const DynamicsModel& m, const Layout& lay, const SegmentLaw& law, const std::vector<ChainNode>& chain,
                  const Vec& dT, const Vec& cafe_mass, bool dynamic, Eval& e, Vec* jd = nullptr, Vec* jl = nullptr,
                  Vec* ju = nullptr);
/// Stiffness of the strand holding a CAFE whose clamp point is at a and moves at va (one cable, N/m).
double strand_stiffness(const DynamicsModel& m, double a, double va);
/// Drive strand forces and the tension change they cause per gap (drive compliance).
void drive_forces(const DynamicsModel& m, const Layout& lay, const Piece& p, double t, const double* y, Eval& e);

/// The ODE right-hand side for Odeint.
struct System {
  System(const DynamicsModel& m, const Layout& l, const Piece* p, long long* evaluation_count)
      : model(&m), lay(l), law(m, l.sub()), piece(p), evaluations(evaluation_count) {}
  const DynamicsModel* model;
  Layout lay;
  SegmentLaw law;
  const Piece* piece;
  mutable Eval eval;
  long long* evaluations;  // shared: Odeint copies the system

  /// Fills `eval` for state y (Layout::size values) at t.
  void evaluate(const double* y, double t) const;
  void evaluate(const Vec& y, double t) const { evaluate(y.data(), t); }
  /// evaluate(), unless `eval` already holds the evaluation at this (y, t) (the step's last
  /// stage is evaluated at its end state). Call forget() whenever the piece changes.
  void evaluate_once(const double* y, double t) const;
  void forget() const { evaluated_y.clear(); }
  mutable Vec evaluated_y{};  // the state `eval` was evaluated at (empty: none), at evaluated_t
  mutable double evaluated_t = 0;

  void operator()(const double* y, double* dy, double t) const;
  void operator()(const Vec& y, Vec& dy, double t) const { (*this)(y.data(), dy.data(), t); }
};

/// Masses (body + payloads) of every CAFE at t, kg.
Vec masses_at(const DynamicsModel& m, double t);
/// Newton on the vertical force balance for CAFEs at x (masses `mass`), from z0 (empty =
/// straight); returns z per vertical DOF.
Vec solve_static(const DynamicsModel& m, const Layout& lay, const Vec& x, const Vec& mass, Vec z0);
DynamicsState unpack(const Layout& lay, const Piece& p, double t, const Vec& y);
Vec pack(const Layout& lay, const DynamicsState& s);
/// The piece [t0, t1] of the trajectories of CAFEs first .. first + count − 1 (positions at
/// t0 minus x0_m, slopes, masses).
Piece piece_from_state(const DynamicsModel& m, int first, int count, double x0_m, double t0, double t1);

}  // namespace cafes::dynamics_detail
