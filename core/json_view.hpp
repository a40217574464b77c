#pragma once
/// Path-aware read access to a JSON document, for validating input at the edges.
///
/// Every accessor that finds a problem throws cafes::InputError naming the source
/// file, the JSON path ("$.tasks[3].position_m") and the reason. Required keys use
/// `at()`, optional keys `find()` (absent and null both mean "not given").
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "cafes/core/error.hpp"

namespace cafes {

class JsonView {
 public:
  /// @param json the node (must outlive the view).
  /// @param source the document's name for messages (a file path, "-" or "").
  /// @param path the JSON path of `json` inside its document, "$" for the root.
  JsonView(const nlohmann::json& json, std::string source, std::string path = "$");

  const nlohmann::json& json() const { return *json_; }
  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }
  /// "source: path", the `where` of an InputError about this node.
  std::string where() const;

  bool is_object() const { return json_->is_object(); }
  bool is_array() const { return json_->is_array(); }
  bool is_string() const { return json_->is_string(); }
  bool is_number() const { return json_->is_number(); }
  bool is_null() const { return json_->is_null(); }

  /// Required member of an object.
  JsonView at(const std::string& key) const;
  /// Optional member: nullopt when absent or null.
  std::optional<JsonView> find(const std::string& key) const;
  /// Array element.
  JsonView at(std::size_t index) const;
  /// Number of elements of an array (throws unless this is an array).
  std::size_t size() const;
  /// Elements of an array.
  std::vector<JsonView> items() const;

  /// A finite number.
  double number() const;
  /// A finite number with lo <= x <= hi.
  double number_in(double lo, double hi) const;
  /// A finite number > 0.
  double positive() const;
  /// A finite number >= 0.
  double non_negative() const;
  /// An integer in [lo, hi].
  long long integer(long long lo, long long hi) const;
  std::string string() const;
  /// A non-empty string.
  std::string nonempty_string() const;
  bool boolean() const;
  /// An array of finite numbers.
  std::vector<double> numbers() const;

  /// Shorthands for members: required and optional-with-default.
  double number(const std::string& key) const { return at(key).number(); }
  double positive(const std::string& key) const { return at(key).positive(); }
  double non_negative(const std::string& key) const { return at(key).non_negative(); }
  double positive_or(const std::string& key, double fallback) const;
  double non_negative_or(const std::string& key, double fallback) const;
  double number_or(const std::string& key, double fallback) const;
  std::string string_or(const std::string& key, const std::string& fallback) const;

  /// Throws unless this is an object (resp. array).
  void expect_object() const;
  void expect_array() const;
  /// Throws unless `$.format` equals `format`.
  void expect_format(const std::string& format) const;

  [[noreturn]] void fail(const std::string& reason) const;
  void require(bool condition, const std::string& reason) const {
    if (!condition) fail(reason);
  }

 private:
  const nlohmann::json* json_;
  std::string source_;
  std::string path_;
};

/// Short textual form of a JSON value for error messages (truncated).
std::string describe(const nlohmann::json& value);

/// Parses a JSON document from a file ("-" = stdin). Unreadable files and syntax
/// errors become InputError naming the file (and byte offset).
nlohmann::json read_json_file(const std::string& path);

}  // namespace cafes
