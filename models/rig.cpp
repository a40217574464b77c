#include "cafes/models/rig.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"

namespace cafes {

const char* to_string(SagModel model) { return model == SagModel::paper ? "paper" : "elastic"; }

double Rig::paper_stiffness_N_per_m() const {
  if (cables.stiffness_N_per_m) return *cables.stiffness_N_per_m;
  return *cables.EA_N / span_m;
}

double Rig::axial_stiffness_N() const {
  if (cables.EA_N) return *cables.EA_N;
  return *cables.stiffness_N_per_m * span_m;
}

namespace {

Drive drive_from_json(const JsonView& v) {
  v.expect_object();
  Drive d;
  const auto speed = v.find("speed_mps");
  const auto radius = v.find("roller_radius_m");
  const auto omega = v.find("roller_speed_rad_s");
  if (speed) {
    if (radius || omega) v.fail("give either speed_mps or roller_radius_m with roller_speed_rad_s, not both");
    d.speed_mps = speed->positive();
  } else if (radius && omega) {
    d.roller_radius_m = radius->positive();
    d.roller_speed_rad_s = omega->positive();
    d.speed_mps = *d.roller_radius_m * *d.roller_speed_rad_s;
  } else if (radius || omega) {
    v.fail(std::string("roller speed needs both roller_radius_m and roller_speed_rad_s; missing ") +
           (radius ? "roller_speed_rad_s" : "roller_radius_m"));
  } else {
    v.at("speed_mps");  // throws: missing required field
  }
  if (const auto m = v.find("max_clamped")) d.max_clamped = static_cast<int>(m->integer(1, 1000000));
  v.plausible("speed_mps", {1e-3, 10, "m/s"});
  return d;
}

Clamp clamp_from_json(const JsonView& v) {
  v.expect_object();
  Clamp c;
  c.switch_time_s = v.non_negative_or("switch_time_s", c.switch_time_s);
  c.engage_delay_s = v.non_negative_or("engage_delay_s", c.engage_delay_s);
  c.cam_radius_m = v.positive_or("cam_radius_m", c.cam_radius_m);
  c.pad_modulus_Pa = v.positive_or("pad_modulus_Pa", c.pad_modulus_Pa);
  c.pad_deformation_m = v.positive_or("pad_deformation_m", c.pad_deformation_m);
  if (const auto f = v.find("friction")) {
    c.friction = f->positive();
    f->require(c.friction <= 2.0, "friction coefficient above 2 is not physical, got " + describe(f->json()));
  }
  c.accel_time_s = v.positive_or("accel_time_s", c.accel_time_s);
  for (const char* key : {"cam_radius_m", "pad_modulus_Pa", "pad_deformation_m", "friction"}) {
    if (v.find(key)) c.check_holding = true;
  }
  return c;
}

Cables cables_from_json(const JsonView& v, SagModel model) {
  v.expect_object();
  Cables c;
  if (const auto n = v.find("count")) c.count = static_cast<int>(n->integer(1, 1000));
  c.pretension_N = v.positive("pretension_N");
  if (const auto k = v.find("stiffness_N_per_m")) c.stiffness_N_per_m = k->positive();
  if (const auto ea = v.find("EA_N")) c.EA_N = ea->positive();
  c.mass_per_m_kg = v.non_negative_or("mass_per_m_kg", 0.0);
  if (const auto b = v.find("breaking_load_N")) {
    c.breaking_load_N = b->positive();
    b->require(*c.breaking_load_N > c.pretension_N,
               "breaking load " + describe(b->json()) + " N does not exceed the pretension " +
                   describe(v.at("pretension_N").json()) + " N");
  }
  if (!c.stiffness_N_per_m && !c.EA_N) {
    v.fail(std::string("the ") + to_string(model) + " sag model needs stiffness_N_per_m or EA_N");
  }
  v.plausible("pretension_N", {1, 1e5, "N"});
  v.plausible("stiffness_N_per_m", {1, 1e8, "N/m"});
  v.plausible("EA_N", {100, 1e9, "N"});
  v.plausible("mass_per_m_kg", {0, 10, "kg/m"});
  v.plausible("breaking_load_N", {10, 1e7, "N"});
  return c;
}

}  // namespace

Rig rig_from_json(const JsonView& v) {
  v.expect_format("cafes.rig/1");
  Rig r;
  r.name = v.string_or("name", "");
  v.string_or("description", "");  // free text for people, checked to be a string
  r.where = v.where();
  r.span_m = v.positive("span_m");
  v.plausible("span_m", {0.1, 2000, "m"});
  if (const auto inc = v.find("incline_deg")) r.incline_rad = inc->number_in(-60, 60) * std::numbers::pi / 180.0;

  const std::string model = v.string_or("sag_model", "paper");
  if (model == "paper") {
    r.sag_model = SagModel::paper;
  } else if (model == "elastic") {
    r.sag_model = SagModel::elastic;
  } else {
    v.at("sag_model").fail("must be \"paper\" or \"elastic\", got \"" + model + "\"");
  }

  r.travel_min_m = 0.0;
  r.travel_max_m = r.span_m;
  if (const auto t = v.find("travel_m")) {
    t->require(t->is_array() && t->size() == 2, "expected [min, max] in metres");
    r.travel_min_m = t->at(0).number();
    r.travel_max_m = t->at(1).number();
    t->require(r.travel_min_m < r.travel_max_m, "min must be below max, got " + describe(t->json()));
    t->require(r.travel_min_m >= 0 && r.travel_max_m <= r.span_m,
               "must lie within the span [0, " + describe(v.at("span_m").json()) + "], got " + describe(t->json()));
  }
  r.min_gap_m = v.non_negative_or("min_gap_m", 0.0);

  if (const auto s = v.find("supports_m")) {
    kRigMaxSupports.check(static_cast<double>(s->size()), s->where());
    const auto items = s->items();
    for (std::size_t i = 0; i < items.size(); ++i) {
      const double x = items[i].number();
      items[i].require(x > 0 && x < r.span_m,
                       "support must be strictly inside the span (0, " + describe(v.at("span_m").json()) +
                           "), got " + describe(items[i].json()));
      items[i].require(r.supports_m.empty() || x > r.supports_m.back(),
                       "supports must be strictly increasing, got " + describe(items[i].json()) + " after " +
                           describe(items[i - (i ? 1 : 0)].json()));
      r.supports_m.push_back(x);
    }
  }
  r.drive = drive_from_json(v.at("drive"));
  if (const auto c = v.find("clamp")) r.clamp = clamp_from_json(*c);
  r.cables = cables_from_json(v.at("cables"), r.sag_model);
  r.damping_N_s_per_m = v.non_negative_or("damping_N_s_per_m", r.damping_N_s_per_m);
  v.expect_all_read();
  return r;
}

Rig load_rig_file(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  return rig_from_json(JsonView(doc, path));
}

Rig rig_from_inline_or_path(const JsonView& view, const std::string& including_file) {
  if (view.is_string()) {
    const std::string rel = view.string();
    std::filesystem::path p(rel);
    if (p.is_relative() && including_file != "-" && !including_file.empty()) {
      p = std::filesystem::path(including_file).parent_path() / p;
    }
    nlohmann::json doc;
    try {
      doc = read_json_file(p.string());
    } catch (const InputError& e) {
      throw InputError(view.where(), "rig file \"" + p.string() + "\": " + e.reason());
    }
    return rig_from_json(JsonView(doc, p.string()));
  }
  view.require(view.is_object(), "expected a rig object or a path to a rig file");
  return rig_from_json(view);
}

nlohmann::json rig_to_json(const Rig& r) {
  nlohmann::json drive = {{"speed_mps", r.drive.speed_mps},
                          {"max_clamped", r.drive.max_clamped ? nlohmann::json(*r.drive.max_clamped) : nullptr}};
  nlohmann::json j = {
      {"format", "cafes.rig/1"},
      {"name", r.name},
      {"span_m", r.span_m},
      {"incline_deg", r.incline_rad * 180.0 / std::numbers::pi},
      {"travel_m", {r.travel_min_m, r.travel_max_m}},
      {"min_gap_m", r.min_gap_m},
      {"supports_m", r.supports_m},
      {"drive", drive},
      {"clamp",
       {{"switch_time_s", r.clamp.switch_time_s},
        {"engage_delay_s", r.clamp.engage_delay_s},
        {"cam_radius_m", r.clamp.cam_radius_m},
        {"pad_modulus_Pa", r.clamp.pad_modulus_Pa},
        {"pad_deformation_m", r.clamp.pad_deformation_m},
        {"friction", r.clamp.friction},
        {"accel_time_s", r.clamp.accel_time_s}}},
      {"cables",
       {{"count", r.cables.count},
        {"pretension_N", r.cables.pretension_N},
        {"stiffness_N_per_m", r.cables.stiffness_N_per_m ? nlohmann::json(*r.cables.stiffness_N_per_m) : nullptr},
        {"EA_N", r.cables.EA_N ? nlohmann::json(*r.cables.EA_N) : nullptr},
        {"mass_per_m_kg", r.cables.mass_per_m_kg},
        {"breaking_load_N", r.cables.breaking_load_N ? nlohmann::json(*r.cables.breaking_load_N) : nullptr}}},
      {"sag_model", to_string(r.sag_model)},
      {"damping_N_s_per_m", r.damping_N_s_per_m}};
  return j;
}

}  // namespace cafes
