// `cafes design GREENHOUSE [-o DESIGN.json] [--svg FILE] [--placement worst|even]`:
// sizes a CAFE installation (lines, supports, pretension, CAFE count) for a greenhouse.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"
#include "cafes/core/output.hpp"
#include "cafes/planner/design/design.hpp"
#include "cafes/planner/design/report.hpp"
#include "cafes/planner/design/greenhouse.hpp"

namespace cafes::cli {

namespace {

struct DesignOptions {
  std::string greenhouse_path;
  std::string output = "-";
  std::string svg_path;
  std::string placement;  ///< override of options.placement
  bool quiet = false;
};

int run_design(const DesignOptions& o) {
  const OutputFiles out({{"-o", o.output}, {"--svg", o.svg_path}});
  Greenhouse g = load_greenhouse_file(o.greenhouse_path);
  if (o.placement == "even") g.placement = Placement::even;
  if (o.placement == "worst") g.placement = Placement::worst;
  DesignResult d;
  try {
    d = design_greenhouse(g);
  } catch (const SolverFailure& e) {
    std::cerr << "solver failure: " << e.what() << "\n";
    return 3;
  }
  out.write({json_text(design_to_json(g, d)), o.svg_path.empty() ? "" : design_svg(g, d)});
  if (!o.quiet) {
    char buf[256];
    std::snprintf(buf, sizeof buf, ", coverage %.2f %% of %.1f m2, placement %s\n", 100 * d.coverage, d.bed_area_m2,
                  to_string(d.placement));
    std::cerr << g.name << ": " << count_of(static_cast<long long>(d.lines.size()), "line") << buf;
    for (std::size_t i = 0; i < d.lines.size(); ++i) {
      const LineDesign& l = d.lines[i];
      if (l.cafes == 0) continue;
      std::snprintf(buf, sizeof buf, "  line %zu at y = %.2f m: ", i, l.y_m);
      std::cerr << buf << count_of(l.cafes, "CAFE") << ", "
                << count_of(static_cast<long long>(l.supports_m.size()), "support");
      std::snprintf(buf, sizeof buf, ", pretension %.1f N and max tension %.0f N per cable, worst sag %.2f mm, cost %.0f\n",
                    l.pretension_N, l.max_tension_per_cable_N, 1000 * l.worst_sag_m, l.cost);
      std::cerr << buf;
      std::snprintf(buf, sizeof buf, "    day of %d tasks planned in %.0f s (closed form %.0f s)%s\n", l.day.tasks,
                    l.day.makespan_s, l.work_time_per_cafe_s,
                    l.cafes_added > 0 ? (", " + std::to_string(l.cafes_added) + " CAFE(s) added to meet the shift").c_str()
                                      : "");
      std::cerr << buf;
    }
    for (const CoverageLoss& l : d.lost_coverage) {
      std::string ids;
      for (const std::string& id : l.obstacles) ids += (ids.empty() ? "" : ", ") + id;
      std::cerr << "  bed " << l.bed << " loses " << fmt("%.2f", l.area_m2) << " m2 of coverage: no line may cross "
                << ids << " (y " << fmt("%.2f", l.y_from_m) << " to " << fmt("%.2f", l.y_to_m) << " m out of reach)\n";
    }
    for (const DesignConstraint& c : d.constraints) {
      if (!c.binding || c.name.rfind("line[0].", 0) != 0) continue;
      std::snprintf(buf, sizeof buf, "  binding %s: %.6g %s of %.6g", c.name.c_str(), c.value, c.unit.c_str(), c.limit);
      std::cerr << buf;
      if (c.multiplier) {
        std::snprintf(buf, sizeof buf, ", multiplier %.6g per %s%s", *c.multiplier, c.unit.c_str(),
                      c.unit == "m" ? " (" : "");
        std::cerr << buf;
        if (c.unit == "m") std::fprintf(stderr, "%.4g per mm of extra allowed sag)", *c.multiplier / 1000);
        std::cerr.flush();
      }
      std::cerr << "\n";
    }
  }
  if (d.ipopt_failures > 0) {
    std::cerr << "warning: Ipopt failed on " << d.ipopt_failures
              << " candidate(s) of the trade-off table (see trade_off[].status); the design is the best of the rest\n";
  }
  if (!d.feasible) {
    std::cerr << "infeasible: line " << d.failed_line << ": " << d.failed_constraint << " cannot be met: " << d.reason
              << "\n";
    return 1;
  }
  if (!o.quiet) {
    std::fprintf(stderr, "total cost %.0f (Ipopt %s, %d solves; NLopt %d evaluations)\n", d.cost,
                 d.ipopt_status.c_str(), d.ipopt_solves, d.nlopt_evaluations);
  }
  return 0;
}

}  // namespace

void setup_design(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<DesignOptions>();
  auto* sub = app.add_subcommand("design", "size a CAFE installation for a greenhouse (cafes.greenhouse/1)");
  sub->add_option("GREENHOUSE", opts->greenhouse_path, "greenhouse JSON (- = stdin)")->required();
  sub->add_option("-o,--output", opts->output, "design JSON (cafes.design/3), - = stdout");
  sub->add_option("--svg", opts->svg_path, "SVG: plan view and worst-case sag profile");
  sub->add_option("--placement", opts->placement, "where CAFEs stand for the sag check (overrides options.placement)")
      ->check(CLI::IsMember({"worst", "even"}));
  sub->add_flag("--quiet", opts->quiet, "no summary on stderr");
  sub->callback([opts, &ctx] { ctx.exit_code = run_design(*opts); });
}

}  // namespace cafes::cli
