#pragma once
/// The paper's scalability study (Fig. "Scalability of the 1.4 kg robot regarding the
/// pretension, cable sag, cable length and number of evenly deployed CAFEs"): for each
/// span and number of evenly spaced CAFEs (x_i = i·S/(n+1), i = 1..n), the largest sag
/// as a function of the pretension per cable, and the pretension needed to keep the
/// largest sag within a limit (found by a bracketing root finder on the rig's own sag
/// model, not on the closed form).
///
/// Each span is a copy of the rig with span_m = S, travel over the whole span and no
/// intermediate supports; everything else (cable count, stiffness, EA, self-weight,
/// sag model) is the rig's. Units: m, kg, N (pretension and tension per cable).
#include <optional>
#include <vector>

#include "cafes/core/limits.hpp"
#include <nlohmann/json_fwd.hpp>

#include "cafes/models/rig.hpp"

namespace cafes {

struct ScaleStudyOptions {
  std::vector<double> spans_m{2, 5, 10, 20, 50};  ///< anchor-to-anchor spans, m (> 0)
  std::vector<int> cafe_counts{1, 2, 4, 8};       ///< CAFEs per span, evenly spaced (>= 1)
  /// Pretension grid per cable, N (> 0); default 100, 200, ..., 3000.
  std::vector<double> pretensions_N = default_pretensions();
  double max_sag_m = 0.013;                        ///< the sag limit, m (> 0)
  double cafe_mass_kg = 1.4;                       ///< mass of each CAFE, kg (> 0)
  /// Upper end of the search for the needed pretension, per cable, N.
  double search_max_pretension_N = 1e6;

  static std::vector<double> default_pretensions() {
    std::vector<double> p;
    for (int i = 1; i <= 30; ++i) p.push_back(100.0 * i);
    return p;
  }
};

/// One curve of the study: one span, one CAFE count.
struct ScaleCurve {
  double span_m = 0;
  int cafes = 0;
  std::vector<double> max_sag_m;               ///< largest sag at each grid pretension, m
  std::vector<double> max_tension_per_cable_N; ///< largest segment tension per cable at each grid pretension, N
  /// Pretension per cable that makes the largest sag equal the limit, N; nullopt
  /// when even search_max_pretension_N is not enough.
  std::optional<double> required_pretension_N;
  /// Largest tension per cable at the required pretension, N.
  std::optional<double> required_max_tension_per_cable_N;
  /// The required pretension exceeds the rig's breaking load (when the rig gives one).
  bool exceeds_breaking_load = false;
};

struct ScaleStudy {
  ScaleStudyOptions options;
  std::vector<ScaleCurve> curves;  ///< spans outer, CAFE counts inner (options order)
  int sag_solves = 0;              ///< number of static solves it took
};

/// The work of a study, in CAFE-solves: every static solve counted by the CAFEs it
/// places plus 16 (the self-weight nodes of the elastic model), with 40 solves per curve
/// allowed for finding the needed pretension. The default study is about 22,000.
double scale_study_work(const ScaleStudyOptions& options);

/// Work limit of a study (docs/limits.md): about 10 s on one core in the slowest case.
inline constexpr WorkLimit kScaleMaxWork{"scale.cafe_solves", 2e7, "CAFE-solves"};

/// Runs the study. Throws std::invalid_argument on bad options (CAFES_REQUIRE) and
/// cafes::Infeasible (with the solver's status) if a sag solve does not converge.
ScaleStudy run_scale_study(const Rig& rig, const ScaleStudyOptions& options);

/// The largest sag (m) of `rig` with `n` CAFEs of `mass_kg` evenly spaced over its span
/// and pretension `pretension_N` per cable.
double even_cafes_max_sag(const Rig& rig, int n, double mass_kg, double pretension_N);

/// The study of `rig` as a `cafes.scale/2` document.
nlohmann::ordered_json scale_to_json(const Rig& rig, const ScaleStudy& study);

}  // namespace cafes
