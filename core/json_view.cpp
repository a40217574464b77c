#include "cafes/core/json_view.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

namespace cafes {

namespace {
const char* type_name(const nlohmann::json& j) { return j.type_name(); }
}  // namespace

std::string describe(const nlohmann::json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

JsonView::JsonView(const nlohmann::json& json, std::string source, std::string path)
    : json_(&json), source_(std::move(source)), path_(std::move(path)) {}

std::string JsonView::where() const { return source_.empty() ? path_ : source_ + ": " + path_; }

void JsonView::fail(const std::string& reason) const { throw InputError(where(), reason); }

void JsonView::expect_object() const {
  require(json_->is_object(), std::string("expected an object, got ") + type_name(*json_));
}

void JsonView::expect_array() const {
  require(json_->is_array(), std::string("expected an array, got ") + type_name(*json_));
}

void JsonView::expect_format(const std::string& format) const {
  expect_object();
  const JsonView f = at("format");
  f.require(f.is_string() && f.json().get<std::string>() == format,
            "expected \"" + format + "\", got " + describe(f.json()));
}

JsonView JsonView::at(const std::string& key) const {
  expect_object();
  const auto it = json_->find(key);
  if (it == json_->end() || it->is_null()) {
    throw InputError(where() + "." + key, "missing required field");
  }
  return JsonView(*it, source_, path_ + "." + key);
}

std::optional<JsonView> JsonView::find(const std::string& key) const {
  expect_object();
  const auto it = json_->find(key);
  if (it == json_->end() || it->is_null()) return std::nullopt;
  return JsonView(*it, source_, path_ + "." + key);
}

JsonView JsonView::at(std::size_t index) const {
  expect_array();
  require(index < json_->size(), "index " + std::to_string(index) + " out of range");
  return JsonView((*json_)[index], source_, path_ + "[" + std::to_string(index) + "]");
}

std::size_t JsonView::size() const {
  expect_array();
  return json_->size();
}

std::vector<JsonView> JsonView::items() const {
  std::vector<JsonView> out;
  const std::size_t n = size();
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(at(i));
  return out;
}

double JsonView::number() const {
  if (json_->is_string()) {
    const auto s = json_->get<std::string>();
    if (s == "NaN" || s == "nan" || s == "Infinity" || s == "-Infinity" || s == "inf") {
      fail("must be a finite number, got " + describe(*json_));
    }
  }
  require(json_->is_number(), std::string("expected a number, got ") + type_name(*json_) + " " +
                                  describe(*json_));
  const double x = json_->get<double>();
  require(std::isfinite(x), "must be a finite number, got " + describe(*json_));
  return x;
}

double JsonView::number_in(double lo, double hi) const {
  const double x = number();
  if (x < lo || x > hi) {
    std::ostringstream os;
    os << "must be in [" << lo << ", " << hi << "], got " << x;
    fail(os.str());
  }
  return x;
}

double JsonView::positive() const {
  const double x = number();
  if (!(x > 0)) {
    std::ostringstream os;
    os << "must be > 0, got " << x;
    fail(os.str());
  }
  return x;
}

double JsonView::non_negative() const {
  const double x = number();
  if (x < 0) {
    std::ostringstream os;
    os << "must be >= 0, got " << x;
    fail(os.str());
  }
  return x;
}

long long JsonView::integer(long long lo, long long hi) const {
  const double x = number();
  require(std::floor(x) == x, "expected an integer, got " + describe(*json_));
  if (x < static_cast<double>(lo) || x > static_cast<double>(hi)) {
    std::ostringstream os;
    os << "must be an integer in [" << lo << ", " << hi << "], got " << x;
    fail(os.str());
  }
  return static_cast<long long>(x);
}

std::string JsonView::string() const {
  require(json_->is_string(), std::string("expected a string, got ") + type_name(*json_));
  return json_->get<std::string>();
}

std::string JsonView::nonempty_string() const {
  std::string s = string();
  require(!s.empty(), "must not be empty");
  return s;
}

bool JsonView::boolean() const {
  require(json_->is_boolean(), std::string("expected true or false, got ") + type_name(*json_));
  return json_->get<bool>();
}

std::vector<double> JsonView::numbers() const {
  std::vector<double> out;
  for (const JsonView& item : items()) out.push_back(item.number());
  return out;
}

double JsonView::positive_or(const std::string& key, double fallback) const {
  const auto v = find(key);
  return v ? v->positive() : fallback;
}

double JsonView::non_negative_or(const std::string& key, double fallback) const {
  const auto v = find(key);
  return v ? v->non_negative() : fallback;
}

double JsonView::number_or(const std::string& key, double fallback) const {
  const auto v = find(key);
  return v ? v->number() : fallback;
}

std::string JsonView::string_or(const std::string& key, const std::string& fallback) const {
  const auto v = find(key);
  return v ? v->string() : fallback;
}

nlohmann::json read_json_file(const std::string& path) {
  std::string text;
  if (path == "-") {
    text.assign(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>());
  } else {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "cannot open file for reading");
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::ostringstream os;
    os << "not valid JSON (byte " << e.byte << "): " << e.what();
    throw InputError(path, os.str());
  }
}

}  // namespace cafes
