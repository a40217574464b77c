#pragma once
/// The estimation problems behind `cafes calibrate` (control/calibration.hpp) and the
/// solver they are handed to, kept apart: a problem only states residuals r(p), their
/// Jacobian and bounds; `solve_least_squares()` (control/calibration_ipopt.cpp) minimises
/// ½‖r(p)‖² with Ipopt and returns the covariance s²·(JᵀJ)⁻¹ at the optimum.
///
/// Two problems (docs/control.md#calibration):
/// - KinematicProblem: the CAFEs' positions along the cable from the commands they obeyed,
///   parameters (drive speed v, engage delay d, start position of every CAFE), an analytic
///   Jacobian;
/// - VerticalProblem: the CAFEs' deflections z from the dynamic model (models/dynamics.hpp)
///   along the fitted trajectories, parameters (pretension per cable, vertical damping),
///   a central-difference Jacobian of simulate().
#include <functional>
#include <string>
#include <vector>

#include "cafes/models/dynamics.hpp"

namespace cafes::control {

/// min ½‖r(p)‖² over lo ≤ p ≤ hi.
class LeastSquaresProblem {
 public:
  virtual ~LeastSquaresProblem() = default;
  virtual int parameters() const = 0;
  virtual int residuals() const = 0;
  virtual void bounds(double* lo, double* hi) const = 0;
  virtual std::vector<double> start() const = 0;
  virtual void residual(const double* p, double* r) const = 0;
  /// Row-major residuals() × parameters().
  virtual void jacobian(const double* p, double* J) const = 0;
};

struct LeastSquaresResult {
  bool ok = false;                 ///< Ipopt reached its tolerance (or an acceptable level)
  std::string status;              ///< Ipopt's return status, e.g. "Solve_Succeeded"
  int iterations = 0;
  std::vector<double> p;           ///< estimate
  double cost = 0;                 ///< ½‖r‖² at p
  double sigma = 0;                ///< s = √(‖r‖² / (m − n)), the residuals' standard deviation
  /// s²·(JᵀJ)⁻¹ at p, row-major n × n; a parameter that the data do not determine (a zero
  /// column of J) gets an infinite variance and zero covariances.
  std::vector<double> covariance;
  std::vector<double> std_error;   ///< √diag(covariance)
};

/// Minimises ½‖r‖² with Ipopt: exact gradient Jᵀr, the Gauss–Newton Hessian JᵀJ, bounds.
LeastSquaresResult solve_least_squares(const LeastSquaresProblem& problem);

/// s²·(JᵀJ)⁻¹ (row-major n × n) of m residuals `r` and Jacobian `J` (row-major m × n).
std::vector<double> least_squares_covariance(const std::vector<double>& J, const std::vector<double>& r, int n);

/// One CAFE's cam starts, as the commands put them: at `start_s` the cam moves to `clamp`;
/// the new velocity takes effect an engage delay later.
struct CamStart {
  double start_s = 0;
  ClampState clamp = ClampState::stationary;
};

/// One measured position.
struct PositionSample {
  int cafe = 0;
  double t_s = 0;
  double x_m = 0;
};

/// x_i(t) = x0_i + v·∫₀ᵗ dir_i(τ) dτ, where dir_i switches to direction(clamp_k) at
/// start_k + d. Parameters p = (v, d, x0_0, …, x0_{n−1}).
class KinematicProblem : public LeastSquaresProblem {
 public:
  KinematicProblem(std::vector<std::vector<CamStart>> starts, std::vector<PositionSample> samples,
                   double speed_mps, double delay_s, std::vector<double> x0_m);
  int parameters() const override { return 2 + static_cast<int>(starts_.size()); }
  int residuals() const override { return static_cast<int>(samples_.size()); }
  void bounds(double* lo, double* hi) const override;
  std::vector<double> start() const override { return start_; }
  void residual(const double* p, double* r) const override;
  void jacobian(const double* p, double* J) const override;
  /// The trajectory of CAFE i with parameters p, knots until t_end_s.
  std::vector<Knot> trajectory(const double* p, int cafe, double t_end_s) const;

 private:
  /// Position, ∂x/∂v and ∂x/∂d of CAFE i at t.
  void position(const double* p, int cafe, double t, double& x, double& dx_dv, double& dx_dd) const;
  std::vector<std::vector<CamStart>> starts_;
  std::vector<PositionSample> samples_;
  std::vector<double> start_;
};

/// One measured deflection: sample k of the simulation grid, CAFE i.
struct DeflectionSample {
  int cafe = 0;
  double t_s = 0;
  double z_m = 0;
};

/// z_i(t) of the dynamic model with the rig's pretension per cable = p[0] and vertical
/// damping = p[1], along given trajectories, from the static equilibrium at t = 0.
/// Residuals are z_measured − z_model at the samples (the model's series sampled every
/// dt_s, linearly interpolated between samples).
class VerticalProblem : public LeastSquaresProblem {
 public:
  VerticalProblem(Rig rig, std::vector<CafeMotion> cafes, std::vector<DeflectionSample> samples, double dt_s,
                  double t_end_s, bool fit_damping);
  int parameters() const override { return fit_damping_ ? 2 : 1; }
  int residuals() const override { return static_cast<int>(samples_.size()); }
  void bounds(double* lo, double* hi) const override;
  std::vector<double> start() const override;
  void residual(const double* p, double* r) const override;
  /// Central differences of residual(), steps 10⁻³ (pretension) and 5·10⁻² (damping) relative.
  void jacobian(const double* p, double* J) const override;
  long long simulations() const { return simulations_; }

 private:
  Rig rig_;
  std::vector<CafeMotion> cafes_;
  std::vector<DeflectionSample> samples_;
  double dt_s_, t_end_s_;
  bool fit_damping_;
  mutable long long simulations_ = 0;
};

}  // namespace cafes::control
