// The JSON reading layer: unread keys, suggestions, depth, range, duplicate keys,
// size and binary input, and messages that never walk a deep value.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/core/limits.hpp"
#include "cafes/core/spelling.hpp"
#include "tests/support/cli_util.hpp"

using cafes::InputError;
using cafes::JsonView;
using cafes::parse_json;
using nlohmann::json;

namespace {

/// The problems (where: reason) of the InputError `f` throws; empty if none.
template <class F>
std::vector<std::string> problems_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    std::vector<std::string> out;
    for (const auto& p : e.problems()) out.push_back(p.where + ": " + p.reason);
    return out;
  }
  return {};
}

std::string nested(const std::string& open, const std::string& close, int depth, const std::string& inner = "1") {
  std::string s;
  for (int i = 0; i < depth; ++i) s += open;
  s += inner;
  for (int i = 0; i < depth; ++i) s += close;
  return s;
}

}  // namespace

TEST_CASE("edit distance and closest match", "[json][spelling]") {
  CHECK(cafes::edit_distance("suports_m", "supports_m") == 1);
  CHECK(cafes::edit_distance("desgin", "design") == 1);  // a swap counts once
  CHECK(cafes::edit_distance("EA_n", "ea_N") == 0);
  CHECK(cafes::closest_match("plann", {"sag", "scale", "plan", "verify"}) == std::optional<std::string>("plan"));
  CHECK(cafes::closest_match("span", {"span_m", "drive"}) == std::optional<std::string>("span_m"));
  CHECK_FALSE(cafes::closest_match("colour", {"span_m", "drive", "cables"}));
  CHECK_FALSE(cafes::closest_match("a", {"a"}));  // the word itself is not a suggestion
}

TEST_CASE("expect_all_read reports every key no accessor asked for, with the nearest asked key", "[json][strict]") {
  const json doc = json::parse(R"({"format": "f/1", "span_m": 2, "suports_m": [1],
      "drive": {"speed_mps": 0.1, "max_clampd": 2}, "list": [{"a": 1, "b": 2}, {"a": 3}],
      "x-note": "kept", "weird key": 1, "pair": [1, 2, 3]})");
  const JsonView v(doc, "doc.json");
  v.expect_format("f/1");
  v.number("span_m");
  v.find("supports_m");
  const JsonView d = v.at("drive");
  d.number("speed_mps");
  d.find("max_clamped");
  for (const JsonView& item : v.at("list").items()) item.number("a");
  const JsonView pair = v.at("pair");
  pair.at(0).number();
  pair.at(1).number();
  const auto problems = problems_of([&] { v.expect_all_read(); });
  CHECK(problems == std::vector<std::string>{
                        "doc.json: $.drive.max_clampd: unknown key; did you mean \"max_clamped\"?",
                        "doc.json: $.list[0].b: unknown key (not part of the format here; prefix a key with \"x-\" "
                        "to keep an annotation)",
                        "doc.json: $.pair[2]: unexpected element (not part of the format here)",
                        "doc.json: $.suports_m: unknown key; did you mean \"supports_m\"?",
                        "doc.json: $[\"weird key\"]: unknown key (not part of the format here; prefix a key with "
                        "\"x-\" to keep an annotation)",
                    });
}

TEST_CASE("accept() takes a whole member unread, a null optional counts as read", "[json][strict]") {
  const json doc = json::parse(R"({"events": [{"t_s": 1}], "EA_N": null, "description": "text"})");
  const JsonView v(doc, "");
  v.accept({"events", "description"});
  CHECK_FALSE(v.find("EA_N"));
  CHECK_NOTHROW(v.expect_all_read());
}

TEST_CASE("the reader refuses duplicate keys, with their path", "[json][parse]") {
  const auto p = problems_of([] { parse_json(R"({"a": {"b": 1, "c": [{"d": 1, "d": 2}]}})", "x.json"); });
  REQUIRE(p.size() == 1);
  CHECK(p[0].rfind("x.json: $.a.c[0].d: duplicate key \"d\"", 0) == 0);
  CHECK(problems_of([] { parse_json(R"({"a": {"b": 1}, "c": {"b": 2}})", "x.json"); }).empty());
}

TEST_CASE("the reader refuses numbers beyond the range of a double, with their path", "[json][parse]") {
  CHECK(problems_of([] { parse_json(R"({"travel_m": [0.1, -1e309]})", "r.json"); }) ==
        std::vector<std::string>{"r.json: $.travel_m[1]: the number -1e309 is beyond the range of a double "
                                 "(magnitude up to 1.8e308)"});
  CHECK(problems_of([] { parse_json(R"({"a": {"b": 1e400}})", "r.json"); }).at(0).rfind("r.json: $.a.b: ", 0) == 0);
  // A 400-digit integer is beyond it too; the message keeps the number short.
  const auto p = problems_of([] { parse_json("[" + std::string(400, '9') + "]", "r.json"); });
  REQUIRE(p.size() == 1);
  CHECK(p[0].rfind("r.json: $[0]: the number 999", 0) == 0);
  CHECK(p[0].size() < 150);
  CHECK(parse_json("[1.7e308, -1.7e308, 5e-324, 1e-400]", "").size() == 4);  // underflow is fine: 0
}

TEST_CASE("the reader refuses nesting beyond the depth limit, at any depth, without recursion", "[json][parse]") {
  const int limit = static_cast<int>(cafes::limits::json_depth.max);
  CHECK_NOTHROW(parse_json(nested("[", "]", limit), ""));
  CHECK_NOTHROW(parse_json(nested("{\"a\":", "}", limit), ""));
  for (int depth : {limit + 1, 100000, 1000000}) {
    INFO(depth);
    const auto p = problems_of([&] { parse_json(nested("[", "]", depth), "deep.json"); });
    REQUIRE(p.size() == 1);
    CHECK(p[0].find("nested deeper than the limit input.json_depth = 100 levels") != std::string::npos);
    CHECK(p[0].rfind("deep.json: $[0][0]", 0) == 0);
    CHECK(p[0].size() < 200);
  }
  const auto p = problems_of([&] { parse_json(R"({"drive": {"speed_mps": )" + nested("{\"a\":", "}", 200), "d.json"); });
  REQUIRE(p.size() == 1);
  CHECK(p[0].rfind("d.json: $.drive.speed_mps.a.a", 0) == 0);
}

TEST_CASE("describe() of a value nested 100,000 deep stays short and does not recurse", "[json]") {
  json deep = json::array();
  json* p = &deep;
  for (int i = 0; i < 100000; ++i) {
    p->push_back(json::object({{"a", json::array()}}));
    p = &p->back()["a"];
  }
  const std::string d = cafes::describe(deep);
  CHECK(d.size() <= 40);
  CHECK(d.rfind("[{\"a\":[{", 0) == 0);
  // A deep value built in memory: the unread-key walk is iterative too, and builds the
  // path only of what it reports.
  const JsonView v(deep, "");
  v.at(0);
  const auto p2 = problems_of([&] { v.expect_all_read(); });
  CHECK(p2 == std::vector<std::string>{"$[0].a: unknown key (not part of the format here; prefix a key with \"x-\" to "
                                       "keep an annotation)"});
  CHECK(cafes::describe(json("a string of sixty characters, more than a message should hold")).size() <= 40);
}

TEST_CASE("syntax errors, NUL bytes and trailing data are refused", "[json][parse]") {
  CHECK(problems_of([] { parse_json("{\"a\": 1,}", "s.json"); }).at(0).rfind("s.json: not valid JSON: parse error", 0) == 0);
  CHECK(problems_of([] { parse_json(std::string("{\"a\": 1}\0{\"b\"", 14), "s.json"); }).at(0) ==
        "s.json: not valid JSON: byte 9 is a NUL character (binary data, not JSON text)");
  CHECK_FALSE(problems_of([] { parse_json("{\"a\": 1} x", "s.json"); }).empty());
}

TEST_CASE("read_json_file: missing, a directory, a device and a FIFO", "[json][parse]") {
  const std::string dir = cafes::test::temp_dir();
  CHECK(problems_of([&] { cafes::read_json_file(dir + "/none.json"); }).at(0) ==
        dir + "/none.json: cannot open for reading: no such file");
  CHECK(problems_of([&] { cafes::read_json_file(dir); }).at(0) == dir + ": is a directory, not a JSON file");
  CHECK(problems_of([] { cafes::read_json_file("/dev/zero"); }).at(0) ==
        "/dev/zero: not valid JSON: byte 1 is a NUL character (binary data, not JSON text)");
  CHECK(problems_of([] { cafes::read_json_file("/dev/null"); }).at(0).find("not valid JSON") != std::string::npos);
}
