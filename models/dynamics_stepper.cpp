// Step-by-step integration of the dynamics (DynamicsStepper): Odeint's controlled
// Dormand–Prince stepper, or for stiff chains its Rosenbrock controller with the structured
// stepper (models/detail/dynamics_rosenbrock.hpp), on the same right-hand side as simulate().
#include <algorithm>
#include <cmath>
#include <functional>

#include <boost/numeric/odeint.hpp>

#include "cafes/core/error.hpp"
#include "cafes/models/detail/dynamics_forces.hpp"
#include "cafes/models/detail/dynamics_rosenbrock.hpp"

namespace cafes {

using namespace dynamics_detail;
namespace odeint = boost::numeric::odeint;

struct DynamicsStepper::Impl {
  const DynamicsModel* model;
  Layout lay;
  Piece piece;
  Vec y;
  double t = 0;
  double h = 1e-4;
  long long steps = 0, evaluations = 0;
};

DynamicsStepper::DynamicsStepper(const DynamicsModel& model, const std::vector<double>& x_m, double t_s)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.model = &model;
  s.lay = layout_of(model);
  CAFES_REQUIRE(!s.lay.compliance, "DynamicsStepper does not model drive compliance");
  CAFES_REQUIRE(static_cast<int>(x_m.size()) == s.lay.n, x_m.size() << " positions for " << s.lay.n << " CAFEs");
  s.t = t_s;
  s.piece.t0 = t_s;
  s.piece.xr0 = x_m;
  s.piece.vr.assign(s.lay.n, 0.0);
  s.piece.mass = masses_at(model, t_s);
  const DynamicsState eq = static_equilibrium(model, x_m, t_s);
  s.y = pack(s.lay, eq);
}

DynamicsStepper::~DynamicsStepper() = default;
DynamicsStepper::DynamicsStepper(DynamicsStepper&&) noexcept = default;
DynamicsStepper& DynamicsStepper::operator=(DynamicsStepper&&) noexcept = default;

void DynamicsStepper::advance(double t1_s, const std::vector<double>& velocity_mps, const std::vector<double>& mass_kg) {
  Impl& s = *impl_;
  CAFES_REQUIRE(t1_s >= s.t && std::isfinite(t1_s), "advance to " << t1_s << " s from " << s.t << " s");
  CAFES_REQUIRE(static_cast<int>(velocity_mps.size()) == s.lay.n && static_cast<int>(mass_kg.size()) == s.lay.n,
                "velocities/masses for " << velocity_mps.size() << "/" << mass_kg.size() << " of " << s.lay.n << " CAFEs");
  // positions now, then the new piece
  for (int i = 0; i < s.lay.n; ++i) s.piece.xr0[i] += s.piece.vr[i] * (s.t - s.piece.t0);
  s.piece.t0 = s.t;
  s.piece.vr = velocity_mps;
  s.piece.mass = mass_kg;
  if (t1_s <= s.t) return;
  System sys(*s.model, s.lay, &s.piece, &s.evaluations);
  const double atol = s.model->options.abs_tol, rtol = s.model->options.rel_tol;
  double t = s.t, h = s.h;
  const auto integrate = [&](auto&& stepper, auto system, auto& y) {
    while (t < t1_s - 1e-12) {
      const bool truncated = h > t1_s - t;  // the last step only reaches t1
      double hs = truncated ? t1_s - t : h;
      if (stepper.try_step(system, y, t, hs) == odeint::success) {
        ++s.steps;
        if (!truncated) h = hs;  // Odeint's suggestion for the next step
      } else {
        h = hs;  // rejected: the smaller step to try
      }
    }
  };
  if (s.model->implicit) {
    integrate(odeint::rosenbrock4_controller<ChainRosenbrock4>(atol, rtol), StiffSystem{&sys}, s.y);
  } else {
    integrate(odeint::make_controlled(atol, rtol, odeint::runge_kutta_dopri5<Vec>()), std::ref(sys), s.y);
  }
  s.h = h;
  s.t = t1_s;
}

void DynamicsStepper::set_positions(const std::vector<double>& x_m) {
  Impl& s = *impl_;
  CAFES_REQUIRE(static_cast<int>(x_m.size()) == s.lay.n, x_m.size() << " positions for " << s.lay.n << " CAFEs");
  s.piece.t0 = s.t;
  s.piece.xr0 = x_m;
}

double DynamicsStepper::time() const { return impl_->t; }
long long DynamicsStepper::steps() const { return impl_->steps; }

DynamicsState DynamicsStepper::state() const {
  const Impl& s = *impl_;
  return unpack(s.lay, s.piece, s.t, s.y);
}

}  // namespace cafes
