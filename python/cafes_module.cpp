// The Python module `cafes`: the commands' documents as dicts.
//
//   import cafes
//   cafes.sag("epfl-1.5m.json", at=[0.643, 0.857])["max_sag_m"]   # 0.0025
//
// Documents go in as dicts (or a path to the file) and come out as the dicts the CLI
// writes (`cafes.sag/2`, `cafes.scale/2`, `cafes.schedule/2`, `cafes.verification/1`,
// `cafes.simulation/2`, `cafes.design/3`): the same library builds both. Bad input raises
// cafes.InputError (a ValueError) whose `where` is the JSON path or argument and `reason`
// what is wrong; a problem without an answer raises cafes.Infeasible. The GIL is released
// while the C++ code runs, and Ctrl-C (SIGINT) during plan, simulate or design raises
// KeyboardInterrupt within about a second.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <functional>
#include <future>
#include <optional>
#include <string>
#include <vector>

#include "cafes/cafes.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/core/format.hpp"

namespace py = pybind11;

namespace {

using cafes::InputError;
using nlohmann::json;

// ------------------------------------------------------------------ JSON <-> Python

/// A Python document (dict, list, number, string, bool, None) as JSON, through Python's
/// own json module (so every value is checked the way a file would be).
json to_json(const py::handle& obj, const std::string& name) {
  const py::object dumps = py::module_::import("json").attr("dumps");
  std::string text;
  try {
    text = py::cast<std::string>(dumps(obj, py::arg("allow_nan") = false));
  } catch (const py::error_already_set& e) {
    throw InputError(name, std::string("not a JSON document: ") + e.what());
  }
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(name, std::string("not a JSON document: ") + e.what());
  }
}

py::object to_python(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return py::none();
    case json::value_t::boolean: return py::bool_(j.get<bool>());
    case json::value_t::number_integer: return py::int_(j.get<long long>());
    case json::value_t::number_unsigned: return py::int_(j.get<unsigned long long>());
    case json::value_t::number_float: return py::float_(j.get<double>());
    case json::value_t::string: return py::str(j.get_ref<const std::string&>());
    case json::value_t::array: {
      py::list out;
      for (const json& x : j) out.append(to_python(x));
      return std::move(out);
    }
    case json::value_t::object: {
      py::dict out;
      for (auto it = j.begin(); it != j.end(); ++it) out[py::str(it.key())] = to_python(it.value());
      return std::move(out);
    }
    default: throw std::runtime_error("unexpected JSON value");
  }
}

py::object to_python(const nlohmann::ordered_json& j) { return to_python(json::parse(j.dump())); }

/// A document argument: a path (str or os.PathLike) or the document itself (a dict).
struct Document {
  std::optional<std::string> path;  ///< read from this file
  json doc;                         ///< or this document
  std::string name;                 ///< for messages when given inline
};

Document document(const py::handle& obj, const std::string& name) {
  const py::object fspath = py::module_::import("os").attr("fspath");
  Document d;
  d.name = name;
  if (py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__")) {
    d.path = py::cast<std::string>(fspath(obj));
  } else if (py::isinstance<py::dict>(obj)) {
    d.doc = to_json(obj, name);
  } else {
    throw InputError(name, "expected a dict (the document) or a path to its file, got " +
                               py::cast<std::string>(py::str(obj.get_type().attr("__name__"))));
  }
  return d;
}

template <class T, class FromJson, class LoadFile>
T read(const Document& d, FromJson from_json, LoadFile load_file) {
  if (d.path) return load_file(*d.path);
  return from_json(cafes::JsonView(d.doc, d.name));
}

cafes::Rig read_rig(const Document& d) {
  return read<cafes::Rig>(d, cafes::rig_from_json, cafes::load_rig_file);
}
cafes::Scenario read_scenario(const Document& d) {
  return read<cafes::Scenario>(d, cafes::scenario_from_json, cafes::load_scenario_file);
}
cafes::Schedule read_schedule(const Document& d) {
  return read<cafes::Schedule>(d, cafes::schedule_from_json, cafes::load_schedule_file);
}
cafes::Greenhouse read_greenhouse(const Document& d) {
  return read<cafes::Greenhouse>(d, cafes::greenhouse_from_json, cafes::load_greenhouse_file);
}

std::vector<double> numbers(const py::handle& obj, const std::string& name) {
  try {
    return py::cast<std::vector<double>>(obj);
  } catch (const py::cast_error&) {
    throw InputError(name, "expected a list of numbers");
  }
}

std::string item(const std::string& name, std::size_t i) { return name + "[" + std::to_string(i) + "]"; }

// ------------------------------------------------------------------ commands

py::object sag(const py::object& rig_arg, const py::object& at, const py::object& masses, const py::object& payloads) {
  const Document rig_doc = document(rig_arg, "rig");
  const std::vector<double> xs = numbers(at, "at");
  if (xs.empty()) throw InputError("at", "give at least one CAFE position");
  std::vector<cafes::CafeLoad> loads;
  for (std::size_t i = 0; i < xs.size(); ++i) loads.push_back({xs[i], 1.4, 0.0, item("at", i), item("at", i), item("at", i)});
  auto per_cafe = [&](const py::object& arg, const char* name, auto set) {
    if (arg.is_none()) return;
    const std::vector<double> v = numbers(arg, name);
    if (v.size() != xs.size()) {
      throw InputError(name, std::to_string(v.size()) + " values for " + std::to_string(xs.size()) + " positions in at");
    }
    for (std::size_t i = 0; i < v.size(); ++i) set(loads[i], v[i], item(name, i));
  };
  per_cafe(masses, "masses", [](cafes::CafeLoad& l, double x, std::string w) { l.mass_kg = x, l.mass_where = w; });
  per_cafe(payloads, "payloads", [](cafes::CafeLoad& l, double x, std::string w) { l.payload_kg = x, l.payload_where = w; });
  nlohmann::ordered_json out;
  {
    py::gil_scoped_release release;
    out = cafes::sag_to_json(cafes::analyse_sag(read_rig(rig_doc), std::move(loads)));
  }
  return to_python(out);
}

py::object scale(const py::object& rig_arg, const py::object& spans_m, const py::object& cafe_counts,
                 const py::object& pretensions_per_cable_N, double max_sag_m, double mass_kg) {
  const Document rig_doc = document(rig_arg, "rig");
  cafes::ScaleStudyOptions o;
  if (!spans_m.is_none()) o.spans_m = numbers(spans_m, "spans_m");
  if (!cafe_counts.is_none()) {
    try {
      o.cafe_counts = py::cast<std::vector<int>>(cafe_counts);
    } catch (const py::cast_error&) {
      throw InputError("cafe_counts", "expected a list of integers");
    }
  }
  if (!pretensions_per_cable_N.is_none()) o.pretensions_N = numbers(pretensions_per_cable_N, "pretensions_per_cable_N");
  o.max_sag_m = max_sag_m;
  o.cafe_mass_kg = mass_kg;
  nlohmann::ordered_json out;
  {
    py::gil_scoped_release release;
    const cafes::Rig rig = read_rig(rig_doc);
    out = cafes::scale_to_json(rig, cafes::run_scale_study(rig, o));
  }
  return to_python(out);
}

/// Runs work(terminate) (which must not touch Python) on a thread of its own while this one,
/// the GIL released, lets Python look at its signals every 50 ms (PyErr_CheckSignals). On Ctrl-C
/// `terminate` turns true — the planner returns at its next poll, the design and the simulation
/// stop at theirs — and once the work has ended this raises KeyboardInterrupt; the work's result
/// is dropped. Only this call stops. Python runs signal handlers only in its main thread: called
/// from another one, this is the work run to its end.
template <class F>
auto interruptible(F work) -> decltype(work(std::function<bool()>{})) {
  std::atomic<bool> stop{false};
  const std::function<bool()> terminate = [&stop] { return stop.load(std::memory_order_relaxed); };
  auto done = std::async(std::launch::async, [&] { return work(terminate); });
  bool signalled = false;
  {
    py::gil_scoped_release release;
    while (done.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      if (signalled) continue;
      py::gil_scoped_acquire acquire;
      signalled = PyErr_CheckSignals() != 0;  // the handler's exception (KeyboardInterrupt) is now set
      stop = signalled;
    }
  }
  if (signalled) throw py::error_already_set();
  return done.get();  // the work's result, or its exception
}

/// An optional argument of type T (None: not given); the argument's name in the error otherwise.
template <class T>
std::optional<T> optional_arg(const py::object& obj, const std::string& name, const char* expected) {
  if (obj.is_none()) return std::nullopt;
  // a bool is an int to Python: refuse it where a number is meant
  if (py::isinstance<py::bool_>(obj)) throw InputError(name, std::string("expected ") + expected + ", got bool");
  try {
    return py::cast<T>(obj);
  } catch (const py::cast_error&) {
    throw InputError(name, std::string("expected ") + expected + ", got " +
                               py::cast<std::string>(py::str(obj.get_type().attr("__name__"))));
  }
}

py::object plan(const py::object& scenario_arg, const py::object& time_limit_s, const py::object& seed,
                 const py::object& stagger_s, const py::object& effort, const py::object& threads) {
  const Document sc_doc = document(scenario_arg, "scenario");
  const std::optional<double> limit = optional_arg<double>(time_limit_s, "time_limit_s", "a number");
  const std::optional<std::uint64_t> seed_value = optional_arg<std::uint64_t>(seed, "seed", "an integer >= 0");
  const std::optional<double> stagger = optional_arg<double>(stagger_s, "stagger_s", "a number");
  const double effort_value = optional_arg<double>(effort, "effort", "a number").value_or(0.0);
  const int threads_value = optional_arg<int>(threads, "threads", "an integer").value_or(cafes::hardware_plan_threads());
  // the CLI's checks (cafes plan --time-limit, --stagger, --effort, --threads)
  if (limit && !(*limit > 0)) throw InputError("time_limit_s", "must be > 0 s, got " + cafes::fmt(*limit));
  if (stagger && !(*stagger >= 0)) throw InputError("stagger_s", "must be >= 0 s, got " + cafes::fmt(*stagger));
  if (!(effort_value >= 0 && effort_value <= 1e6))
    throw InputError("effort", "must be in [0, 1e6], got " + cafes::fmt(effort_value));
  if (threads_value < 1 || threads_value > cafes::kMaxPlanThreads)
    throw InputError("threads", "must be in [1, " + std::to_string(cafes::kMaxPlanThreads) + "], got " +
                                    std::to_string(threads_value));
  const json out = interruptible([&](const std::function<bool()>& terminate) {
    const cafes::Scenario sc = read_scenario(sc_doc);
    cafes::PlanOptions po;
    po.time_limit_s = limit.value_or(sc.options.time_limit_s);
    po.seed = seed_value.value_or(sc.options.seed);
    po.stagger_s = stagger.value_or(sc.options.stagger_s);
    po.effort = effort_value;
    po.threads = threads_value;
    po.terminate = terminate;
    const cafes::PlanResult r = cafes::plan(sc, po);
    if (r.status == cafes::PlanStatus::infeasible) throw cafes::Infeasible(r.reason);
    if (r.status == cafes::PlanStatus::timeout) {
      throw cafes::Infeasible("no schedule: " + (r.reason.empty() ? std::string("none found") : r.reason) +
                              " (time limit " + cafes::fmt(po.time_limit_s) + " s)");
    }
    const cafes::Schedule s = cafes::build_schedule(sc, r);
    const std::vector<cafes::Violation> vs = cafes::verify_schedule(sc, s);
    if (!vs.empty()) {
      throw cafes::Infeasible("the planner's schedule fails verification (" + std::to_string(vs.size()) +
                              " violation(s)); first: " + vs.front().rule + ": " + vs.front().message);
    }
    return cafes::schedule_to_json(s);
  });
  return to_python(out);
}

py::object verify(const py::object& scenario_arg, const py::object& schedule_arg) {
  const Document sc_doc = document(scenario_arg, "scenario");
  const Document sch_doc = document(schedule_arg, "schedule");
  json out;
  {
    py::gil_scoped_release release;
    const cafes::Scenario sc = read_scenario(sc_doc);
    out = cafes::verification_to_json(sc, cafes::verify_schedule(sc, read_schedule(sch_doc)));
  }
  return to_python(out);
}

/// simulate()'s keyword options, each the field of the same name (ScheduleSimulationOptions,
/// DynamicsOptions).
cafes::ScheduleSimulationOptions simulation_options(const py::kwargs& kw) {
  cafes::ScheduleSimulationOptions o;
  cafes::DynamicsOptions& m = o.model;
  for (const auto& [key_obj, value] : kw) {
    const std::string key = py::cast<std::string>(key_obj);
    try {
      if (key == "dt_s") o.dt_s = py::cast<double>(value);
      else if (key == "tail_s") o.tail_s = py::cast<double>(value);
      else if (key == "settle_fraction") o.settle_fraction = py::cast<double>(value);
      else if (key == "settle_floor_m") o.settle_floor_m = py::cast<double>(value);
      else if (key == "payloads") o.payloads = py::cast<bool>(value);
      else if (key == "damping_N_s_per_m") m.damping_N_s_per_m = py::cast<double>(value);
      else if (key == "cable_nodes") m.cable_nodes = py::cast<int>(value);
      else if (key == "cable_mass_per_m_kg") m.cable_mass_per_m_kg = py::cast<double>(value);
      else if (key == "cable_strain_damping_s") m.cable_strain_damping_s = py::cast<double>(value);
      else if (key == "drive_compliance") m.drive_compliance = py::cast<bool>(value);
      else if (key == "drive_EA_N") m.drive_EA_N = py::cast<double>(value);
      else if (key == "drive_damping_ratio") m.drive_damping_ratio = py::cast<double>(value);
      else if (key == "drive_tension_coupling") m.drive_tension_coupling = py::cast<bool>(value);
      else throw InputError(key, "unknown option of simulate()");
    } catch (const py::cast_error&) {
      throw InputError(key, "wrong type: " + py::cast<std::string>(py::str(value.get_type().attr("__name__"))));
    }
  }
  return o;
}

py::object simulate(const py::object& scenario_arg, const py::object& schedule_arg, const py::kwargs& kw) {
  const Document sc_doc = document(scenario_arg, "scenario");
  const Document sch_doc = document(schedule_arg, "schedule");
  cafes::ScheduleSimulationOptions o = simulation_options(kw);
  const json out = interruptible([&](const std::function<bool()>& terminate) {
    o.terminate = terminate;
    return cafes::simulation_to_json(cafes::simulate(read_scenario(sc_doc), read_schedule(sch_doc), o));
  });
  return to_python(out);
}

py::object design(const py::object& greenhouse_arg) {
  const Document g_doc = document(greenhouse_arg, "greenhouse");
  const json out = interruptible([&](const std::function<bool()>& terminate) {
    const cafes::Greenhouse g = read_greenhouse(g_doc);
    return cafes::design_to_json(g, cafes::design_greenhouse(g, terminate));
  });
  return to_python(out);
}

}  // namespace

PYBIND11_MODULE(cafes, m) {
  m.doc() = "Planner for cable-driven collaborative floating end-effectors (CAFEs): the cafes commands' "
            "documents as dicts.";
  m.attr("__version__") = cafes::version();

  // Kept for the life of the process (never destroyed after the interpreter is gone).
  static auto& input_error = *new py::exception<InputError>(m, "InputError", PyExc_ValueError);
  static auto& infeasible = *new py::exception<cafes::Infeasible>(m, "Infeasible", PyExc_RuntimeError);
  input_error.doc() = "Bad input: `where` is the JSON path or argument at fault, `reason` what is wrong.";
  infeasible.doc() = "The input is well formed but the problem it states has no answer.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object exc = py::reinterpret_borrow<py::object>(input_error)(e.what());
      exc.attr("where") = e.where();
      exc.attr("reason") = e.reason();
      PyErr_SetObject(input_error.ptr(), exc.ptr());
    } catch (const cafes::Infeasible& e) {
      PyErr_SetString(infeasible.ptr(), e.what());
    }
  });

  m.def("sag", &sag, py::arg("rig"), py::arg("at"), py::arg("masses") = py::none(), py::arg("payloads") = py::none(),
        "Static sag of CAFEs at the positions `at` (m) on `rig` (a dict or a path): the cafes.sag/2 document. "
        "Masses default to 1.4 kg, payloads to 0 kg.");
  m.def("scale", &scale, py::arg("rig"), py::arg("spans_m") = py::none(), py::arg("cafe_counts") = py::none(),
        py::arg("pretensions_per_cable_N") = py::none(), py::arg("max_sag_m") = 0.013, py::arg("mass_kg") = 1.4,
        "The paper's scalability study on `rig`: the cafes.scale/2 document.");
  m.def("plan", &plan, py::arg("scenario"), py::arg("time_limit_s") = py::none(), py::arg("seed") = py::none(),
        py::arg("stagger_s") = py::none(), py::arg("effort") = py::none(), py::arg("threads") = py::none(),
        "Clamp timetables for `scenario` (a dict or a path), checked by the verifier: the cafes.schedule/2 document. "
        "The options are those of `cafes plan` (--time-limit, --seed, --stagger, --effort, --threads); None: the "
        "scenario's options, effort 0 (search until the time limit), one search per hardware thread. Raises "
        "Infeasible when there is none.");
  m.def("verify", &verify, py::arg("scenario"), py::arg("schedule"),
        "The independent check of `schedule` against `scenario`: the cafes.verification/1 document.");
  m.def("simulate", &simulate, py::arg("scenario"), py::arg("schedule"),
        "Replays `schedule` on the dynamic model: the cafes.simulation/2 document. Options (keywords): dt_s, "
        "tail_s, settle_fraction, settle_floor_m, payloads, damping_N_s_per_m, cable_nodes, cable_mass_per_m_kg, "
        "cable_strain_damping_s, drive_compliance, drive_EA_N, drive_damping_ratio, drive_tension_coupling.");
  m.def("design", &design, py::arg("greenhouse"),
        "Sizes a CAFE installation for `greenhouse` (a dict or a path): the cafes.design/3 document.");
}
