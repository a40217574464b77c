// `cafes scale RIG [--spans ...] [--cafes ...] [--pretensions ...] [--max-sag M] [-o OUT.json] [--svg FILE]`:
// the paper's scalability study — largest sag vs pretension per span and number of
// evenly spaced CAFEs, and the pretension needed to hold a sag limit.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/number_list.hpp"
#include "cafes/core/output.hpp"
#include "cafes/core/plausible.hpp"
#include "cafes/models/rig.hpp"
#include "cafes/models/scale.hpp"
#include "cafes/models/scale_svg.hpp"
#include "cafes/core/format.hpp"

namespace cafes::cli {

namespace {

struct ScaleOptions {
  std::string rig_path;
  std::string spans, cafes, pretensions;
  double max_sag_m = 0.013;
  double mass_kg = 1.4;
  std::string model;
  std::string output = "-";
  std::string svg;
};

/// Right-aligned text in a column of `width` characters.
std::string pad(const std::string& text, std::size_t width) {
  return text.size() >= width ? text : std::string(width - text.size(), ' ') + text;
}

ScaleStudyOptions study_options(const ScaleOptions& o) {
  ScaleStudyOptions s;
  if (!o.spans.empty()) {
    s.spans_m = parse_number_list(o.spans, "--spans", true);
    for (double x : s.spans_m) {
      if (!(x > 0)) throw InputError("--spans", "spans must be > 0 m, got " + fmt("%g", x));
      if (x > 10000) throw InputError("--spans", "spans above 10 km are not supported, got " + fmt("%g", x));
      check_plausible(x, {0.1, 2000, "m"}, "--spans");
    }
  }
  if (!o.cafes.empty()) {
    s.cafe_counts.clear();
    for (double x : parse_number_list(o.cafes, "--cafes", true)) {
      if (!(x >= 1 && x <= 10000 && std::floor(x) == x)) {
        throw InputError("--cafes", "CAFE counts are integers in [1, 10000], got " + fmt("%g", x));
      }
      s.cafe_counts.push_back(static_cast<int>(x));
    }
  }
  if (!o.pretensions.empty()) {
    s.pretensions_N = parse_number_list(o.pretensions, "--pretensions", true);
    for (double x : s.pretensions_N) {
      if (!(x > 0)) throw InputError("--pretensions", "pretensions must be > 0 N, got " + fmt("%g", x));
      check_plausible(x, {1, 1e5, "N"}, "--pretensions");
    }
  }
  if (!(o.max_sag_m > 0 && std::isfinite(o.max_sag_m))) {
    throw InputError("--max-sag", "must be > 0 m, got " + fmt("%g", o.max_sag_m));
  }
  check_plausible(o.max_sag_m, {1e-4, 1, "m"}, "--max-sag");
  if (!(o.mass_kg > 0 && std::isfinite(o.mass_kg))) {
    throw InputError("--mass", "must be > 0 kg, got " + fmt("%g", o.mass_kg));
  }
  check_plausible(o.mass_kg, {0.05, 100, "kg"}, "--mass");
  s.max_sag_m = o.max_sag_m;
  s.cafe_mass_kg = o.mass_kg;
  kScaleMaxWork.check(scale_study_work(s), "--spans x --cafes x --pretensions");
  return s;
}

int run_scale(const ScaleOptions& o) {
  const OutputFiles out({{"-o", o.output}, {"--svg", o.svg}});
  Rig rig = load_rig_file(o.rig_path);
  if (o.model == "paper") rig.sag_model = SagModel::paper;
  if (o.model == "elastic") rig.sag_model = SagModel::elastic;
  const ScaleStudyOptions so = study_options(o);
  const ScaleStudy st = run_scale_study(rig, so);

  const nlohmann::ordered_json j = scale_to_json(rig, st);
  out.write({json_text(j), o.svg.empty() ? std::string() : scale_svg(rig, st)});

  // Summary: the needed-pretension table.
  std::cerr << "scalability study on rig \"" << rig.name << "\" (" << to_string(rig.sag_model) << " model, "
            << rig.cables.count << " cables, " << so.cafe_mass_kg << " kg CAFEs), pretension per cable for a largest sag of "
            << so.max_sag_m * 1000 << " mm:\n";
  std::cerr << pad("span (m)", 10);
  for (int n : so.cafe_counts) std::cerr << pad(std::to_string(n) + (n == 1 ? " CAFE" : " CAFEs"), 14);
  std::cerr << "\n";
  for (double span : so.spans_m) {
    std::cerr << fmt("%10g", span);
    for (int n : so.cafe_counts) {
      for (const ScaleCurve& c : st.curves) {
        if (c.span_m != span || c.cafes != n) continue;
        std::string cell = c.required_pretension_N ? fmt("%.0f N", *c.required_pretension_N) : "unreachable";
        if (c.exceeds_breaking_load) cell += "!";
        std::cerr << pad(cell, 14);
      }
    }
    std::cerr << "\n";
  }
  if (rig.cables.breaking_load_N) {
    std::cerr << "(! = above the breaking load " << *rig.cables.breaking_load_N << " N per cable)\n";
  }
  return 0;
}

}  // namespace

void setup_scale(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<ScaleOptions>();
  auto* sub = app.add_subcommand("scale",
                                 "The paper's scalability study: sag vs pretension vs span vs CAFE count, and the "
                                 "pretension needed for a sag limit");
  sub->add_option("RIG", opts->rig_path, "rig JSON (cafes.rig/1), - for stdin")->required();
  sub->add_option("--spans", opts->spans, "spans, m: S1,S2,... or start:stop:step (default 2,5,10,20,50)");
  sub->add_option("--cafes", opts->cafes, "CAFE counts per span: N1,N2,... (default 1,2,4,8)");
  sub->add_option("--pretensions", opts->pretensions,
                  "pretension grid per cable, N: T1,T2,... or start:stop:step (default 100:3000:100)");
  sub->add_option("--max-sag", opts->max_sag_m, "sag limit, m (default 0.013)");
  sub->add_option("--mass", opts->mass_kg, "mass of each CAFE, kg (default 1.4)");
  sub->add_option("--model", opts->model, "override the rig's sag model")->check(CLI::IsMember({"paper", "elastic"}));
  sub->add_option("-o,--output", opts->output, "output JSON file (default stdout)");
  sub->add_option("--svg", opts->svg, "write the charts to this SVG file");
  sub->callback([opts, &ctx] { ctx.exit_code = run_scale(*opts); });
}

}  // namespace cafes::cli
