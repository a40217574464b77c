// `cafes sag RIG --at X1,X2,... [--mass KG | --masses M1,M2,...] [-o OUT.json]`:
// static sag at each CAFE, segment tensions and anchor forces from the rig's model.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/number_list.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/core/output.hpp"
#include "cafes/core/plausible.hpp"
#include "cafes/models/clamp_force.hpp"
#include "cafes/models/rig.hpp"
#include "cafes/models/sag_report.hpp"
#include "cafes/core/format.hpp"

namespace cafes::cli {

namespace {

struct SagOptions {
  std::string rig_path;
  std::string at;          ///< "--at" list, m
  std::string loads_path;  ///< "--loads" load-case JSON
  double mass_kg = 1.4;
  std::string masses;      ///< "--masses" list, kg
  std::string payloads;    ///< "--payloads" list, kg
  std::string model;       ///< override of the rig's sag model
  std::string output = "-";
  bool mass_given = false;
};

std::vector<CafeLoad> loads_from_options(const SagOptions& o, bool mass_given) {
  std::vector<CafeLoad> out;
  if (!o.loads_path.empty()) {
    if (!o.at.empty()) throw InputError("--at", "give either --at or --loads, not both");
    if (mass_given || !o.masses.empty() || !o.payloads.empty()) {
      throw InputError("--loads", "the load case gives the masses; do not combine with --mass/--masses/--payloads");
    }
    const nlohmann::json doc = read_json_file(o.loads_path);
    return load_case_from_json(JsonView(doc, o.loads_path));
  }
  if (o.at.empty()) throw InputError("--at", "give the CAFE positions (--at X1,X2,...) or a load case (--loads FILE)");
  const std::vector<double> xs = parse_number_list(o.at, "--at");
  kSagMaxCafes.check(static_cast<double>(xs.size()), "--at");
  if (mass_given && !o.masses.empty()) throw InputError("--masses", "give either --mass or --masses, not both");
  auto value = [](const char* option, std::size_t i) { return std::string(option) + " (value " + std::to_string(i + 1) + ")"; };
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const std::string at = value("--at", i);
    out.push_back({xs[i], o.mass_kg, 0.0, at, mass_given ? "--mass" : at, at});
  }
  if (mass_given) check_plausible(o.mass_kg, kCafeMassRange, "--mass");
  if (!o.masses.empty()) {
    const std::vector<double> masses = parse_number_list(o.masses, "--masses");
    if (masses.size() != xs.size()) {
      throw InputError("--masses", std::to_string(masses.size()) + " masses for " + std::to_string(xs.size()) +
                                       " positions in --at");
    }
    for (std::size_t i = 0; i < xs.size(); ++i) {
      out[i].mass_kg = masses[i], out[i].mass_where = value("--masses", i);
      check_plausible(masses[i], kCafeMassRange, out[i].mass_where);
    }
  }
  if (!o.payloads.empty()) {
    const std::vector<double> payloads = parse_number_list(o.payloads, "--payloads");
    if (payloads.size() != xs.size()) {
      throw InputError("--payloads", std::to_string(payloads.size()) + " payloads for " +
                                         std::to_string(xs.size()) + " positions in --at");
    }
    for (std::size_t i = 0; i < xs.size(); ++i) {
      out[i].payload_kg = payloads[i], out[i].payload_where = value("--payloads", i);
      check_plausible(payloads[i], kPayloadRange, out[i].payload_where);
    }
  }
  return out;
}

int run_sag(const SagOptions& o, bool mass_given) {
  const OutputFiles out({{"-o", o.output}});
  Rig rig = load_rig_file(o.rig_path);
  if (o.model == "paper") rig.sag_model = SagModel::paper;
  if (o.model == "elastic") rig.sag_model = SagModel::elastic;
  std::vector<CafeLoad> cafes = loads_from_options(o, mass_given);

  const SagReport rep = analyse_sag(rig, std::move(cafes));
  for (const std::string& w : rep.warnings) std::cerr << "warning: " << w << "\n";
  const SagResult& r = rep.result;
  const HoldingCheck& worst_clamp = rep.clamp;
  const int n_cables = rig.cables.count;
  const nlohmann::ordered_json j = sag_to_json(rep);
  out.write({json_text(j)});

  // Human summary.
  std::cerr << "rig \"" << rig.name << "\": span " << rig.span_m << " m, " << rig.supports_m.size()
            << " supports, " << n_cables << " cables at " << rig.cables.pretension_N << " N, "
            << to_string(rig.sag_model) << " model\n";
  for (std::size_t i = 0; i < rep.cafes.size(); ++i) {
    std::cerr << "  CAFE " << i + 1 << " at " << fmt("%.4g", rep.cafes[i].position_m) << " m, "
              << fmt("%.3g", rep.cafes[i].mass_kg + rep.cafes[i].payload_kg) << " kg: sag "
              << fmt("%.3f", r.sag_m[i] * 1000) << " mm\n";
  }
  std::cerr << "max sag " << fmt("%.3f", r.max_sag_m * 1000) << " mm at " << fmt("%.4g", r.max_sag_position_m)
            << " m; max tension " << fmt("%.1f", r.max_tension_total_N / n_cables) << " N per cable";
  if (rig.cables.breaking_load_N) {
    std::cerr << " (breaking load " << *rig.cables.breaking_load_N << " N, safety factor "
              << fmt("%.2f", *rig.cables.breaking_load_N * n_cables / r.max_tension_total_N) << ")";
  }
  std::cerr << "; anchor load " << fmt("%.1f", r.anchor_load_total_N) << " N total\n";
  std::cerr << "clamp: holds " << fmt("%.2f", worst_clamp.holding_force_N) << " N, needs "
            << fmt("%.2f", worst_clamp.required_force_N) << " N (safety factor "
            << fmt("%.2f", worst_clamp.safety_factor) << ")\n";
  if (rig.cables.breaking_load_N && r.max_tension_total_N / n_cables > *rig.cables.breaking_load_N) {
    std::cerr << "warning: the cable tension exceeds the breaking load\n";
  }
  return 0;
}

}  // namespace

void setup_sag(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<SagOptions>();
  auto* sub = app.add_subcommand("sag", "Static sag at each CAFE, segment tensions and anchor loads");
  sub->add_option("RIG", opts->rig_path, "rig JSON (cafes.rig/1), - for stdin")->required();
  sub->add_option("--at", opts->at, "CAFE positions along the cable, m: X1,X2,...");
  sub->add_option("--loads", opts->loads_path,
                  "load case JSON instead of --at: {\"format\": \"cafes.loads/1\", \"cafes\": [{\"position_m\", "
                  "\"mass_kg\", \"payload_kg\"}]}");
  auto* mass = sub->add_option("--mass", opts->mass_kg, "mass of every CAFE, kg (default 1.4)");
  sub->add_option("--masses", opts->masses, "mass of each CAFE, kg: M1,M2,... (order of --at)");
  sub->add_option("--payloads", opts->payloads, "payload of each CAFE, kg: P1,P2,... (order of --at)");
  sub->add_option("--model", opts->model, "override the rig's sag model")->check(CLI::IsMember({"paper", "elastic"}));
  sub->add_option("-o,--output", opts->output, "output JSON file (default stdout)");
  sub->callback([opts, mass, &ctx] { ctx.exit_code = run_sag(*opts, mass->count() > 0); });
}

}  // namespace cafes::cli
