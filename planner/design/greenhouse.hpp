#pragma once
/// A greenhouse to equip with CAFE lines (`cafes.greenhouse/1`), the input of
/// `cafes design`.
///
/// Frame: plan view, origin at a corner of the house; x along the cable lines (m),
/// y across them (m). Lines run along x between end anchors at x = 0 and
/// x = length_m; intermediate supports may only stand at posts (posts_x_m).
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cafes/models/rig.hpp"

namespace cafes {

struct Rig;

class JsonView;

/// A simple polygon in the plan view, vertices (x, y) in m, counter-clockwise after
/// loading (clockwise input is reversed), no repeated closing vertex.
struct PlanPolygon {
  std::string id;
  std::vector<std::pair<double, double>> vertices_m;
};

/// What an obstacle stops.
enum class Blocks {
  work,  ///< not worked (cut out of the beds); a cable line may pass over it (a heater, a path)
  line,  ///< not worked, and no cable line may cross it (a column row, a wall)
};
const char* to_string(Blocks blocks);

/// An area cut out of the beds.
struct Obstacle : PlanPolygon {
  Blocks blocks = Blocks::work;
};

/// An open band of y no cable line may lie in, m: the y extent of one or more `line`
/// obstacles (their union where they overlap), widened on both sides by the clearance a
/// line keeps from them (limits.min_gap_m).
struct LineBan {
  double lo_m = 0, hi_m = 0;
  std::vector<std::string> obstacles;  ///< ids of the obstacles that make it
};

/// The robot as far as the design is concerned.
struct DesignCafe {
  double mass_kg = 1.4;      ///< mass of one CAFE (arm, clamp, battery), kg
  double length_m = 0.12;    ///< body length along the cable, m
  double reach_m = 0.6;      ///< horizontal arm reach from the line, m
  double cost = 1500;        ///< price of one CAFE, cost units
  double payload_kg = 0.0;   ///< payload carried while working (adds to the load), kg
};

/// The parallel load-carrying cables of one line.
struct DesignCable {
  int count = 6;                    ///< parallel cables per line (loads are shared)
  double EA_N = 27222;              ///< axial stiffness of one cable, N
  double mass_per_m_kg = 0.006;     ///< self-weight of one cable, kg/m
  double breaking_load_N = 7000;    ///< breaking load of one cable, N
  double cost_per_m = 0.5;          ///< price of one cable per metre, cost units/m
};

struct DesignWork {
  double tasks_per_m2_per_day = 2;  ///< tasks per m² of covered bed per day
  double task_duration_s = 20;      ///< arm time per task, s
  double shift_s = 28800;           ///< working time per day, s
};

struct DesignLimits {
  double max_sag_m = 0.02;              ///< largest sag the arm can compensate, m
  double safety_factor = 4;             ///< on the cable breaking load (> 1)
  double max_anchor_load_N = 30000;     ///< force one end anchor may take (all cables), N
  double min_gap_m = 0.02;              ///< clearance between neighbouring CAFE bodies, m
};

struct DesignCosts {
  double support = 150;         ///< one intermediate support, cost units
  double anchor_per_kN = 20;    ///< end anchor price per kN of design load, cost units/kN
  double line_fixed = 800;      ///< drive, rollers, controller per line, cost units
};

/// Where the line's CAFEs are assumed to stand when checking sag.
enum class Placement {
  worst,  ///< anywhere they can go: the placement that sags most (default)
  even,   ///< evenly spaced along the line, x_i = i·L/(N+1) (the paper's scalability study)
};

struct Greenhouse {
  std::string name;
  std::string source;                  ///< file it was read from (for messages)
  double length_m = 0;                 ///< along x, anchor to anchor, m
  double width_m = 0;                  ///< along y, m
  std::vector<PlanPolygon> beds;       ///< crop beds (inside the house)
  std::vector<Obstacle> obstacles;     ///< areas removed from the beds
  std::vector<double> posts_x_m;       ///< structural posts, sorted, in [0, length_m], m
  DesignCafe cafe;
  DesignCable cable;
  double speed_mps = 0.105;            ///< drive strand speed, m/s
  double switch_time_s = 0.3;          ///< clamp switch time, s
  double cam_radius_m = 0.01;          ///< clamp: Hertz contact parameters (see models/clamp_force.hpp)
  double pad_modulus_Pa = 2.0e7;
  double pad_deformation_m = 0.0005;
  double friction = 0.8;
  double accel_time_s = 0.05;          ///< time to reach strand speed after clamp-on, s
  DesignWork work;
  DesignLimits limits;
  DesignCosts costs;
  Placement placement = Placement::worst;
  /// Fixed line positions (y, m) instead of the fewest-lines placement; empty = choose.
  std::vector<double> lines_y_m;
  /// Most CAFEs per line the enumeration tries beyond the throughput minimum.
  int max_extra_cafes = 3;
  /// Fixed CAFE count per line (still checked against the throughput); nullopt = choose.
  std::optional<int> cafes_per_line;
  /// Seed of the representative days (planner/design/throughput.hpp) and of their planning.
  std::uint64_t seed = 1;
};

/// The bands of y no line may lie in (LineBan), sorted, disjoint; empty without `line`
/// obstacles. A line at y crosses a band when lo < y < hi.
std::vector<LineBan> line_bans(const Greenhouse& house);
/// The band a line at `y_m` would cross, or nullptr.
const LineBan* crossed_ban(const std::vector<LineBan>& bans, double y_m);
/// "crosses the line obstacle column-row (y 5.9 to 6.1 m, with the 0.02 m clearance)".
std::string describe_crossing(const LineBan& ban);

/// Reads and validates a greenhouse. Every problem throws InputError naming the
/// JSON path and the reason.
Greenhouse greenhouse_from_json(const JsonView& view);
/// Loads a greenhouse file ("-" = stdin).
Greenhouse load_greenhouse_file(const std::string& path);

/// Gives `rig` the greenhouse's CAFE drive speed and clamp (cam radius, pads, friction,
/// acceleration time); every other field of `rig` is left as it is.
void apply_cafe_hardware(const Greenhouse& g, Rig& rig);

const char* to_string(Placement placement);

/// The rig of one line of the house: the house length between the anchors, CAFE centres
/// travelling [body/2, length − body/2], the greenhouse's drive, clamp and cables at
/// `pretension_N` per cable, supports at `supports_m`, the elastic sag model.
Rig line_rig(const Greenhouse& house, double pretension_N, const std::vector<double>& supports_m);

}  // namespace cafes
