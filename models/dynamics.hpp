#pragma once
/// Dynamics of the CAFEs on the line (docs/models.md#dynamics, paper eq. "equation of
/// motion"): every CAFE i obeys
///
///     m_i·z̈_i = T_l·sin θ_l + T_r·sin θ_r − m_i·g·cos α − c·ż_i
///
/// with the segment tensions T from the rig's sag model (paper: T = count·(k·max(0, L − L′)
/// + T_pre); elastic: T = count·EA·max(0, L/L₀ − 1), L₀ = L′/(1 + T_pre/EA)), L the
/// stretched segment length, L′ its chord, α the rig incline. Each CAFE's position along
/// the cable x_i(t) is imposed by the schedule's trajectory knots (piecewise linear);
/// anchors and intermediate supports pin z = 0. The ODE is integrated by Boost.Odeint
/// (Dormand–Prince 5(4), or for stiff chains the linearly implicit Rosenbrock 4(3) with
/// structured stage solves, models/detail/dynamics_rosenbrock.hpp; adaptive step, dense
/// output), restarted at every knot, payload change and clamp-effect time so no kink of
/// x(t) is stepped over; on a line with supports each bay is integrated on its own
/// (DynamicsOptions::split_bays), restarted also when a CAFE reaches or leaves a support.
///
/// Refinements (DynamicsOptions):
/// - lumped cable mass: `cable_nodes` massive nodes per gap between neighbouring CAFEs
///   (MoorDyn-style lumped-mass chain; vertical DOF, the nodes stay evenly spaced between
///   the gap's ends as the CAFEs move), tension-only segments, Kelvin–Voigt strain-rate
///   damping;
/// - drive compliance: each CAFE gets a horizontal DOF tied to the cable it clamps by the
///   elastic strand (a cable pinned at both line ends — the two drive rollers or the two
///   anchors: k_d = EA_d·(1/a + 1/(S − a)) at clamp point a), so a clamp-on shows the
///   velocity transient of the real rig; the strand force also changes the clamped
///   strand's tension in every load segment (the coupling into vertical motion).
///
/// Frames and units (SI): x along the cable from the left anchor (m); z is the deflection
/// from the straight anchor-to-anchor chord, up positive (m; sag = −z; on a level rig
/// z is vertical). Tensions are totals over the rig's `cables.count` parallel cables (N).
/// Times in s from the start of the schedule.
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cafes/models/kinematics.hpp"
#include "cafes/models/rig.hpp"

namespace cafes {

/// Extra mass a CAFE carries over a time interval (a payload).
struct PayloadInterval {
  double start_s = 0;   ///< s
  double end_s = 0;     ///< s (> start_s)
  double mass_kg = 0;   ///< kg (>= 0)
};

/// One CAFE as the dynamic model sees it.
struct CafeMotion {
  std::string id;
  double mass_kg = 1.4;                   ///< body mass, kg (> 0)
  /// Nominal position of the centre along the cable vs time (piecewise linear, sorted by
  /// t_s; constant before the first and after the last knot), m.
  std::vector<Knot> trajectory;
  std::vector<PayloadInterval> payloads;  ///< carried payloads (added to mass_kg)
};

/// The ODE integrator (docs/models.md#dynamics).
enum class Integrator {
  automatic,       ///< dormand_prince (rosenbrock is chosen explicitly: it takes more steps, docs/models.md#dynamics)
  dormand_prince,  ///< explicit Dormand–Prince 5(4) (Odeint runge_kutta_dopri5)
  rosenbrock,      ///< linearly implicit Rosenbrock 4(3) (Odeint rosenbrock4, structured stage solves); not with drive compliance
};
const char* to_string(Integrator integrator);

struct DynamicsOptions {
  /// Vertical damping c per CAFE, N·s/m; nullopt = the rig's damping_N_s_per_m.
  std::optional<double> damping_N_s_per_m;

  // (a) lumped cable mass
  /// Interior lumped nodes per gap (anchor–CAFE, CAFE–CAFE, CAFE–anchor); 0 = off.
  /// With nodes, cable self-weight and inertia are modelled explicitly (any sag model).
  int cable_nodes = 0;
  /// Mass per metre of one cable, kg/m; nullopt = the rig's cables.mass_per_m_kg.
  std::optional<double> cable_mass_per_m_kg;
  /// Kelvin–Voigt relaxation time τ, s: strain-rate damping tension = count·τ·EA·ε̇ in
  /// every segment when cable_nodes > 0 (MoorDyn's BA = τ·EA).
  double cable_strain_damping_s = 1e-3;

  // (b) drive strand horizontal compliance
  bool drive_compliance = false;
  /// EA of the clamped strand (one cable), N; nullopt = Rig::axial_stiffness_N().
  std::optional<double> drive_EA_N;
  /// Damping ratio ζ of each CAFE–strand mode: c_d = 2ζ·√(k_d·m).
  double drive_damping_ratio = 0.1;
  /// The strand force changes the clamped strand's tension in the load segments
  /// (the mechanism by which clamp-on impulses reach the vertical motion).
  bool drive_tension_coupling = true;

  // integrator and its error control
  Integrator integrator = Integrator::automatic;
  /// Integrate every bay (the CAFEs between two neighbouring pinned points: anchors,
  /// supports) as its own ODE, with its own step size and restarts, when nothing couples the
  /// bays (no drive compliance, no cable nodes): exact (a pinned point uncouples its two
  /// sides) and much faster on long lines with supports. false: the whole line as one ODE.
  bool split_bays = true;
  double abs_tol = 1e-9;    ///< absolute tolerance on every state component (m, m/s)
  double rel_tol = 1e-7;    ///< relative tolerance
};

/// A change of a CAFE's clamp as seen in its trajectory: the velocity along the cable
/// changes at t_s (a command's effect time).
struct ClampEvent {
  double t_s = 0;                          ///< effect time, s
  int cafe = 0;                            ///< index into DynamicsModel::cafes
  ClampState clamp = ClampState::stationary;  ///< the clamp in effect from t_s
  // filled by simulate():
  double peak_deviation_m = 0;   ///< max |z − z_static| of this CAFE in the event's window, m
  double settling_time_s = 0;    ///< see SimulationSettings (settling time), s
  bool settled = true;           ///< false: still outside the band when the window closed
  double window_end_s = 0;       ///< the next clamp event on the line (or the end), s
};

/// The immutable model: rig, CAFEs and options, validated, with derived constants.
/// Build it with make_dynamics_model(); pass it by const reference.
struct DynamicsModel {
  Rig rig;
  std::vector<CafeMotion> cafes;   ///< left to right (the order never changes: no passing)
  DynamicsOptions options;
  // derived
  double damping_N_s_per_m = 0;    ///< c, N·s/m
  double cable_mass_per_m_kg = 0;  ///< one cable, kg/m (0 when self-weight is not modelled)
  bool self_weight = false;        ///< cable weight lumped onto the nodes (elastic model or cable_nodes > 0)
  double gravity_normal_mps2 = 0;  ///< g·cos(incline), m/s²
  double gravity_along_mps2 = 0;   ///< g·sin(incline), m/s² (acts on x with drive compliance)
  double drive_EA_N = 0;           ///< EA of the clamped strand, N
  std::vector<double> breakpoints_s;  ///< sorted restart times (knots, payload changes), s
  std::vector<ClampEvent> events;     ///< every clamp event, sorted by time (then CAFE)
  double last_motion_s = 0;        ///< time of the last knot / payload change, s
  bool implicit = false;           ///< integrated by the Rosenbrock stepper (options.integrator resolved)
};

/// Validates and builds the model. Throws std::invalid_argument (CAFES_REQUIRE) for
/// empty or unsorted trajectories, positions outside (0, span), CAFEs out of order,
/// non-positive masses, cable_nodes with zero cable mass, the Rosenbrock integrator with
/// drive compliance.
DynamicsModel make_dynamics_model(const Rig& rig, std::vector<CafeMotion> cafes,
                                  const DynamicsOptions& options = {});

/// The dynamic state at one instant (the ODE state, unpacked).
struct DynamicsState {
  double t_s = 0;
  std::vector<double> z_m, zdot_mps;   ///< per CAFE: deflection (up +) m, its rate m/s
  std::vector<double> x_m, xdot_mps;   ///< per CAFE along the cable, m, m/s (imposed unless drive compliance)
  /// Lumped cable nodes, gap g (0 = left anchor to first CAFE) node k at g·cable_nodes + k:
  std::vector<double> node_z_m, node_zdot_mps;
  /// Drive compliance: clamp point of each CAFE on its clamped cable, m, and its speed, m/s.
  std::vector<double> clamp_point_m, clamp_point_mps;
};

/// Nominal position of CAFE i at t (its trajectory), m.
double nominal_position_m(const DynamicsModel& model, int cafe, double t_s);
/// CAFE i's mass at t (body + payloads then), kg.
double cafe_mass_kg(const DynamicsModel& model, int cafe, double t_s);

/// Static equilibrium of the vertical DOFs for CAFEs standing at `x_m` (one per CAFE,
/// sorted) with the masses at t_s: Newton on the chain's force balance (tridiagonal
/// analytic Jacobian). The result has velocities 0, x = x_m; without drive coupling.
DynamicsState static_equilibrium(const DynamicsModel& model, const std::vector<double>& x_m, double t_s);

/// Mechanical energy, J: kinetic (vertical; horizontal with drive compliance) + gravity
/// (normal component) + elastic energy of every segment (+ drive springs). Conserved
/// by the model when every CAFE stands still, c = 0 and there is no strain-rate damping.
double mechanical_energy_J(const DynamicsModel& model, const DynamicsState& state);

/// Largest segment tension (total over cables) touching each CAFE in `state`, N.
std::vector<double> cafe_peak_segment_tension_N(const DynamicsModel& model, const DynamicsState& state);

struct SimulationSettings {
  std::optional<double> t_end_s;   ///< end of the simulation, s; nullopt = last motion + tail_s
  double tail_s = 3.0;             ///< extra time after the last motion (settling), s
  double dt_s = 0.01;              ///< output sampling interval, s (> 0)
  bool record_series = true;       ///< keep the sampled x, z series
  bool record_states = false;      ///< keep the full state at every sample (tests)
  /// Settling: after a clamp event (window = until the next clamp event on the line or
  /// the end), the settling time is the last instant |z − z_static(t)| exceeds the band
  /// max(settle_fraction · peak deviation in the window, settle_floor_m), minus the
  /// event time (0 when it never exceeds it). z_static(t) is the static equilibrium at
  /// the nominal positions x(t).
  double settle_fraction = 0.05;
  double settle_floor_m = 1e-6;    ///< m
  /// Start from this state (at t = 0) instead of the static equilibrium; x and the clamp
  /// points are used with drive compliance only.
  std::optional<DynamicsState> initial;
  /// Work limits: simulate() refuses (std::invalid_argument) a run of more than
  /// max_samples output samples (sample_count()) before it starts, and stops with
  /// SimulationLimitExceeded when its integrator steps (all threads together) exceed
  /// max_steps — it counts them every 256 steps of a thread, so it stops at most 256 per
  /// thread later — or a static reference grid of one piece would have more points.
  long long max_samples = 100'000'000;
  long long max_steps = 500'000'000;
  /// Threads integrating the bays at once (DynamicsOptions::split_bays); 0 = one per
  /// hardware thread. The result does not depend on it.
  int jobs = 0;
  /// The caller's stop (empty: none): polled every 256 integrator steps of each thread, so
  /// it must be thread-safe and cheap (e.g. read an atomic flag); true stops the run and
  /// simulate() throws Interrupted. A signal stops it too (core/cancel.hpp).
  std::function<bool()> terminate;
};

/// Thrown by simulate() when a run reaches SimulationSettings::max_steps.
struct SimulationLimitExceeded : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Number of output samples simulate() takes over [0, t_end]: k·dt below t_end, then t_end.
long long sample_count(double t_end_s, double dt_s);

/// Per-CAFE summary of a simulation.
struct CafeDynamics {
  std::string id;
  double peak_sag_m = 0;           ///< max over t of −z (largest downward deflection), m
  double peak_sag_time_s = 0;      ///< when, s
  double peak_deviation_m = 0;     ///< max |z − z_static(t)| (dynamic transient), m
  double settling_time_s = 0;      ///< max over this CAFE's clamp events, s
  double peak_tension_total_N = 0; ///< max tension of the segments touching it, total over the cables, N
  double peak_position_error_m = 0;  ///< max |x − x_nominal| (0 unless drive compliance), m
  double peak_speed_mps = 0;       ///< max |ẋ| along the cable, m/s
  std::vector<int> events;         ///< indices into SimulationResult::events
};

struct SimulationResult {
  double duration_s = 0;           ///< simulated time, s
  double wall_time_s = 0;          ///< computing time, s
  double real_time_factor = 0;     ///< duration / wall time
  // sampled series (record_series): sample s, CAFE i at [s·n + i]
  std::vector<double> t_s;
  std::vector<double> x_m;
  std::vector<double> z_m;
  std::vector<double> max_tension_total_N;  ///< largest segment tension on the line per sample (total), N
  std::vector<DynamicsState> states;  ///< record_states only
  std::vector<ClampEvent> events;     ///< the model's events with their settling figures
  std::vector<CafeDynamics> cafes;
  double peak_tension_total_N = 0;          ///< over the line and the run (total over the cables), N
  double peak_deviation_m = 0;        ///< over all CAFEs, m
  long long steps = 0;                ///< accepted integrator steps
  long long rhs_evaluations = 0;
  long long restarts = 0;             ///< integration pieces
};

/// Replays the model's trajectories from the static equilibrium at t = 0.
SimulationResult simulate(const DynamicsModel& model, const SimulationSettings& settings = {});

/// Step-by-step integration for motion decided as it goes (a digital twin): between two
/// calls every CAFE moves at a constant velocity along the cable from where it is, with
/// constant masses. The model's trajectories are not used (only its rig, CAFE count and
/// options); drive compliance is not available here. Immutable model, mutable stepper.
class DynamicsStepper {
 public:
  /// Starts from the static equilibrium of `model` at positions x_m at t_s.
  DynamicsStepper(const DynamicsModel& model, const std::vector<double>& x_m, double t_s = 0);
  ~DynamicsStepper();
  DynamicsStepper(DynamicsStepper&&) noexcept;
  DynamicsStepper& operator=(DynamicsStepper&&) noexcept;

  /// Integrates to t1_s (>= time()) with x_i(t) = x_i + velocity_mps[i]·(t − time())
  /// and the masses mass_kg (body + payload). CAFEs keep their order (precondition).
  void advance(double t1_s, const std::vector<double>& velocity_mps, const std::vector<double>& mass_kg);
  /// Moves CAFEs instantly (a slip or a knot passing a roller): z and ż stay.
  void set_positions(const std::vector<double>& x_m);
  double time() const;
  /// The state now (x, z, ż per CAFE; cable nodes).
  DynamicsState state() const;
  long long steps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cafes
