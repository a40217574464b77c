#pragma once
/// The smooth structural model of one cable line that the design optimiser hands to
/// Ipopt, with exact first derivatives.
///
/// Taut-string theory (docs/models.md#static-sag): between supports the cable is a simply supported
/// string, sag z(x) = M(x)/H with M the bending moment of a simply supported beam
/// carrying the same loads, H the total horizontal tension (count · pretension). The
/// elastic model (models/sag.hpp) differs by the stretch of the cable; the optimiser
/// carries that difference as calibration factors κ (elastic ÷ taut at the current
/// design), iterated to a fixed point and re-checked with the elastic model.
///
/// Units: N, m, N·m. Loads are totals over the line's parallel cables.
#include <string>
#include <vector>

namespace cafes::design {

/// Worst bending moment a packed train of equal loads can cause on one span.
struct TrainMoment {
  double moment_Nm = 0;     ///< max over train position and over x of M(x), N·m
  double dmoment_dspan = 0; ///< d moment / d span, N (exact, one-sided at kinks)
  int loads = 0;            ///< loads of the train that fit on the span (≤ the count given)
  double first_m = 0;       ///< position of the train's first load from the span's left end, m
  double at_m = 0;          ///< where the worst moment occurs, from the span's left end, m
};

/// The worst moment on a simply supported span of length `span_m` carrying up to
/// `count` loads of `load_N` each at centre distance ≥ `pitch_m`, plus a uniform load
/// `w_N_per_m`. Loads packed at the minimum pitch are worst for the moment at any point
/// (the influence line is a triangle peaked there); the train position is then
/// optimal in closed form (for w = 0 the classic rule: midspan halfway between the
/// resultant and the critical load), clamped to the span; with w > 0 the parabola
/// vertices between loads are candidates too.
TrainMoment worst_train_moment(double span_m, int count, double load_N, double pitch_m, double w_N_per_m);

/// Largest moment on a span of length `span_m` with point loads `load_N` at `at_m`
/// (from the span's left end, inside [0, span]) and uniform load `w_N_per_m`, N·m.
double span_max_moment(double span_m, const std::vector<double>& at_m, double load_N, double w_N_per_m);

/// Largest end reaction (shear) a train of up to `count` loads at `pitch_m` can cause
/// on a span: packed against one end. Sets `dshear_dspan`.
double worst_end_shear(double span_m, int count, double load_N, double pitch_m, double w_N_per_m,
                       double* dshear_dspan = nullptr);

/// Data of one line's continuous design problem.
struct LineProblemData {
  double length_m = 0;          ///< anchor to anchor, m
  int cables = 1;               ///< parallel cables
  int cafes = 1;                ///< CAFEs on the line
  double load_N = 0;            ///< weight of one CAFE with payload, N
  double pitch_m = 0;           ///< minimum centre distance of neighbours, m
  double w_N_per_m = 0;         ///< self-weight of all cables, N/m
  // Costs (cost units).
  double cost_fixed = 0;        ///< CAFEs + line fixed + cable: independent of the variables
  double cost_support = 0;      ///< per intermediate support
  double cost_anchor_per_N = 0; ///< per N of design load of one end anchor (two anchors counted)
  // Limits.
  double max_sag_m = 0;
  double max_tension_N = 0;     ///< per cable: breaking load / safety factor
  double max_anchor_N = 0;      ///< one end anchor, all cables
  double clamp_holding_N = 0;   ///< μ·F_c of one clamp
  double cafe_mass_kg = 0;      ///< CAFE + payload (for the clamp requirement)
  double accel_mps2 = 0;        ///< acceleration at clamp-on (strand speed / accel time)
  // Elastic-model calibration (elastic ÷ taut at the current design).
  double kappa_sag = 1, kappa_tension = 1;
  /// true: variables (pretension, span) with supports = length/span − 1 (the continuous
  /// relaxation, worst-case placement). false: the span layout is fixed; variable
  /// pretension only, with `fixed_moment_Nm`, `fixed_shear_N`, `fixed_supports`.
  bool relaxed = true;
  double span_min_m = 0, span_max_m = 0;  ///< bounds of the relaxed span, m
  double fixed_moment_Nm = 0, fixed_shear_N = 0;
  int fixed_supports = 0;
};

/// Constraint order of LineProblem::g.
enum LineConstraint { kSag = 0, kTension = 1, kAnchor = 2, kClamp = 3, kLineConstraints = 4 };
const char* constraint_name(int which);
const char* constraint_unit(int which);

/// The NLP handed to Ipopt. Variables x[0] = pretension of one cable in kN (scaled
/// for conditioning), x[1] = span between supports in m (relaxed problems only).
/// minimise f(x) s.t. g_i(x) ≤ upper_i; all g's are in SI units (m, N).
class LineProblem {
 public:
  explicit LineProblem(LineProblemData data);
  const LineProblemData& data() const { return d_; }
  int n() const { return d_.relaxed ? 2 : 1; }
  int m() const { return kLineConstraints; }
  void bounds(double* x_lo, double* x_hi) const;
  void upper(double* g_hi) const;
  /// A starting point inside the bounds.
  std::vector<double> start() const;
  double f(const double* x) const;
  void grad_f(const double* x, double* grad) const;
  void g(const double* x, double* out) const;
  /// Dense Jacobian, row-major m() × n().
  void jac_g(const double* x, double* jac) const;

  /// Moment and shear of the current span (relaxed: from x[1]; else fixed) with derivatives.
  void span_terms(const double* x, double& M, double& dM, double& V, double& dV) const;

 private:
  LineProblemData d_;
};

}  // namespace cafes::design
