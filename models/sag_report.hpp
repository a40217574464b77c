#pragma once
/// The static sag of one load case as `cafes sag` reports it (`cafes.sag/2`): every CAFE
/// checked (on the span, clamp holding), the rig's sag model solved, the worst clamp
/// kept. Frames and units as in models/sag.hpp.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cafes/core/limits.hpp"
#include "cafes/core/plausible.hpp"
#include "cafes/models/clamp_force.hpp"
#include "cafes/models/rig.hpp"
#include "cafes/models/sag.hpp"

namespace cafes {

class JsonView;

/// A CAFE of the load case.
struct CafeLoad {
  double position_m = 0;    ///< along the cable from the left anchor, m
  double mass_kg = 1.4;     ///< CAFE body, kg
  double payload_kg = 0.0;  ///< payload it carries, kg
  std::string where;        ///< option or JSON path naming it (its position) in messages
  std::string mass_where;   ///< naming its mass; "" = where
  std::string payload_where;  ///< naming its payload; "" = where
};

/// Work limit of one load case (docs/limits.md).
inline constexpr WorkLimit kSagMaxCafes{"sag.cafes", 100000, "CAFEs"};
/// Plausible ranges of a CAFE's mass and payload.
inline const PlausibleRange kCafeMassRange{0.05, 100, "kg"};
inline const PlausibleRange kPayloadRange{0, 1000, "kg"};

struct SagReport {
  Rig rig;
  std::vector<CafeLoad> cafes;  ///< input order
  SagResult result;
  HoldingCheck clamp{};         ///< the CAFE with the smallest clamp safety factor
  std::vector<std::string> warnings;  ///< plausible but unusual input (a position outside the travel range)
};

/// Checks every CAFE (position inside the span, and check_cafe_load: mass, payload,
/// clamp holding; InputError at its `where`s) and solves the rig's sag model. A solver
/// that does not converge throws Infeasible.
SagReport analyse_sag(const Rig& rig, std::vector<CafeLoad> cafes);

/// Reads a load case (`cafes.loads/1`: {"cafes": [{"position_m", "mass_kg", "payload_kg"}]}).
std::vector<CafeLoad> load_case_from_json(const JsonView& view);

nlohmann::ordered_json sag_to_json(const SagReport& report);

}  // namespace cafes
