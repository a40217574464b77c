#pragma once
/// Strict, path-aware read access to a JSON document, for validating input at the edges.
///
/// Every accessor that finds a problem throws cafes::InputError naming the source
/// file, the JSON path ("$.tasks[3].position_m") and the reason. Required keys use
/// `at()`, optional keys `find()` (absent and null both mean "not given").
///
/// No key is ever ignored. The view records every key it hands out (at, find, the
/// shorthands, expect_format, accept); `expect_all_read()` then reports every key of
/// the document that no accessor asked for, with its path and the nearest key the
/// loader did ask for in that object ("did you mean \"supports_m\"?"). Keys starting
/// with "x-" are the user's own annotations and are never reported. The file reader
/// refuses nesting deeper than limits::json_depth, numbers beyond the range of a
/// double, duplicate keys and documents larger than limits::input_bytes, each with the
/// path where it happened.
///
/// A loader for a new format needs nothing else:
///
///   Foo foo_from_json(const JsonView& v) {
///     v.expect_format("cafes.foo/1");
///     Foo f;
///     f.span_m = v.positive("span_m");              // required
///     f.gap_m = v.non_negative_or("gap_m", 0.0);    // optional, with its default
///     v.plausible("span_m", {0.1, 2000, "m"});      // a warning for 20000 m (an error under --strict)
///     v.accept({"notes"});                          // defined by the format, not needed here
///     v.expect_all_read();                          // any other key: exit 2, named
///     return f;
///   }
///   Foo load_foo_file(const std::string& path) {
///     const nlohmann::json doc = read_json_file(path);
///     return foo_from_json(JsonView(doc, path));
///   }
///
/// Nested loaders (a rig inside a scenario) can call expect_all_read() on their own node
/// too; it checks the subtree below the view it is called on. Call it once every field
/// is read and before cross-field checks, so that a misspelt optional key is reported
/// as such rather than through the default it left in place.
#include <nlohmann/json.hpp>

#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cafes/core/error.hpp"
#include "cafes/core/plausible.hpp"

namespace cafes {

class JsonView {
 public:
  /// A view of a whole document (or of any JSON value), with its own record of what was read.
  /// @param json the node (must outlive the view).
  /// @param source the document's name for messages (a file path, "-" or "").
  /// @param path the JSON path of `json` inside its document, "$" for the root.
  JsonView(const nlohmann::json& json, std::string source, std::string path = "$");

  const nlohmann::json& json() const { return *json_; }
  const std::string& source() const;
  /// The JSON path of this node ("$.tasks[3].position_m"), worked out when asked for (views
  /// are made by the million, their paths are needed when something is reported).
  std::string path() const;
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

  /// Marks keys of this object as known without reading them: members the format
  /// defines that this loader does not need. Absent keys are fine.
  void accept(std::initializer_list<const char*> keys) const;
  /// Throws InputError listing every key below this node that no accessor handed out
  /// (and every array element never read), each with its path and, when one is near,
  /// the key the loader asked for instead. Keys starting with "x-" are skipped.
  void expect_all_read() const;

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

  /// Plausibility (core/plausible.hpp) of this number, named by this node's path.
  void plausible(const PlausibleRange& range, const std::string& hint = {}) const;
  /// The same for the member `key` when it is given.
  void plausible(const std::string& key, const PlausibleRange& range, const std::string& hint = {}) const;

  /// Throws unless this is an object (resp. array).
  void expect_object() const;
  void expect_array() const;
  /// Throws unless `$.format` equals `format`.
  void expect_format(const std::string& format) const;

  [[noreturn]] void fail(const std::string& reason) const;
  void require(bool condition, const std::string& reason) const {
    if (!condition) fail(reason);
  }

  struct Log;  ///< what was read, shared by all views of one document

 private:
  JsonView(const nlohmann::json& json, std::shared_ptr<Log> log, const nlohmann::json* parent);
  /// The view of `value`, a member or element of this node, noted as read.
  JsonView child(const nlohmann::json& value) const;

  const nlohmann::json* json_;
  std::shared_ptr<Log> log_;
  const nlohmann::json* parent_;  ///< the object or array holding json_ (nullptr: the log's root)
};

/// Short textual form of a JSON value for error messages (at most about 40 characters;
/// never walks deeper than that, whatever the nesting).
std::string describe(const nlohmann::json& value);

/// The JSON path of member `key` of the node at `path`: "$.span_m", or "$[\"a b\"]"
/// for keys that are not plain identifiers.
std::string json_path_key(const std::string& path, const std::string& key);

/// Parses a JSON document from a file, a FIFO, a device or "-" (stdin), reading at most
/// limits::input_bytes. Every problem is an InputError naming the file: cannot open
/// (missing, a directory, no permission), too large, not valid JSON (line, column),
/// nesting deeper than limits::json_depth, a number beyond the range of a double or a
/// duplicate key (each with its JSON path).
nlohmann::json read_json_file(const std::string& path);
/// The same checks on a document held in memory; `source` names it in messages.
nlohmann::json parse_json(const std::string& text, const std::string& source);

}  // namespace cafes
