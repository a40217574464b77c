#pragma once
/// The linearly implicit stepper of the stiff dynamics (models/dynamics.hpp): Odeint's
/// rosenbrock4 (Shampine's L-stable 4(3) Rosenbrock method: its coefficients, its step-size
/// controller `rosenbrock4_controller` and its dense output `rosenbrock4_dense_output`),
/// with the stage systems solved in O(V) through the chain's structure instead of Odeint's
/// dense LU (O(V³) with V vertical DOFs), on std::vector states (Odeint's rosenbrock4 is
/// written for ublas, whose storage does not compile as C++20 in Boost 1.74).
///
/// State y = (z, ż), V each; f(y, t) = (ż, a(z, ż, t)). Every force acts along a segment
/// between two neighbours of the chain (anchors, supports, CAFEs, cable nodes in x order),
/// so ∂a/∂z = A and ∂a/∂ż = B are tridiagonal in chain order (a pinned member between two
/// DOFs uncouples them) and the Jacobian is J = [[0, I], [A, B]]. A stage solve
/// (I/(γh) − J)·(u, w) = (f, g) reduces, with c = 1/(γh), to
///
///     (c²·I − c·B − A)·u = g + (c·I − B)·f,    w = c·u − f,
///
/// one tridiagonal solve (Thomas; the matrix is diagonally dominant: A is a stiffness matrix
/// over masses, B a damping matrix over masses). A and B are built by finite differences with
/// three colours per block (every third DOF in chain order perturbed at once: 6 evaluations
/// of f), ∂f/∂t by one more. Drive compliance (horizontal DOFs) is not covered: such models
/// use Dormand–Prince.
#include <boost/numeric/odeint.hpp>

#include "cafes/models/detail/dynamics_forces.hpp"

namespace cafes::dynamics_detail {

/// J = [[0, I], [A, B]] with A, B tridiagonal in chain order, and ∂f/∂t.
struct ChainJacobian {
  std::vector<int> order;   ///< vertical DOFs in chain order
  Vec Ad, Al, Au;           ///< A at chain position k: (k, k), (k, k−1), (k, k+1)
  Vec Bd, Bl, Bu;
  Vec dfdt;                 ///< 2V
};

/// The right-hand side and its Jacobian, for the stepper below.
struct StiffSystem {
  const System* system;
  void rhs(const Vec& y, Vec& dy, double t) const;
  /// f(y, t) in `f0` and the Jacobian at (y, t).
  void jacobian(const Vec& y, double t, const Vec& f0, ChainJacobian& J) const;
};

/// Odeint's rosenbrock4 with the structured stage solve (same interface, so that Odeint's
/// rosenbrock4_controller and rosenbrock4_dense_output drive it).
class ChainRosenbrock4 {
 public:
  using value_type = double;
  using state_type = Vec;
  using deriv_type = Vec;
  using time_type = double;
  using resizer_type = boost::numeric::odeint::initially_resizer;
  using wrapped_state_type = boost::numeric::odeint::state_wrapper<state_type>;
  using wrapped_deriv_type = boost::numeric::odeint::state_wrapper<deriv_type>;
  using stepper_category = boost::numeric::odeint::stepper_tag;
  using order_type = unsigned short;
  static constexpr order_type stepper_order = 4;
  static constexpr order_type error_order = 3;
  order_type order() const { return stepper_order; }

  void do_step(const StiffSystem& sys, const state_type& x, time_type t, state_type& xout, time_type dt, state_type& xerr);
  void prepare_dense_output();
  void calc_state(time_type t, state_type& x, const state_type& x_old, time_type t_old, const state_type& x_new,
                  time_type t_new) const;
  template <class StateType>
  void adjust_size(const StateType& x) {
    resize(x.size());
  }
  long long jacobians() const { return jacobians_; }

 private:
  void resize(std::size_t n);
  /// In place: b ← (I/(γ·dt) − J)⁻¹·b.
  void solve(Vec& b, double dt);
  boost::numeric::odeint::default_rosenbrock_coefficients<double> c_;
  ChainJacobian J_;
  Vec dxdt_, dxdtnew_, xtmp_, g1_, g2_, g3_, g4_, g5_, cont3_, cont4_;
  Vec tri_a_, tri_b_, tri_c_, tri_r_;  // tridiagonal system and its right-hand side
  long long jacobians_ = 0;
};

}  // namespace cafes::dynamics_detail
