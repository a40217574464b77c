#include "cafes/core/json_view.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <functional>
#include <iostream>
#include <istream>
#include <sstream>
#include <streambuf>
#include <unordered_map>
#include <unordered_set>

#include "cafes/core/limits.hpp"
#include "cafes/core/spelling.hpp"

namespace cafes {

namespace {

/// A set of node addresses: one bit per 8 bytes of address space (a node takes 16), in
/// pages of 64 Ki bits made as they are needed. A document's nodes are read by the
/// million, mostly in the order they were built, close together in memory: marking or
/// looking one up touches the bits the previous one did, where a hash table would touch a
/// random place in a table of many megabytes.
class NodeSet {
 public:
  void insert(const nlohmann::json* node) {
    const auto [key, bit] = split(node);
    Page* page = find(key);
    if (!page) {
      page = last_ = pages_.emplace(key, std::make_unique<Page>()).first->second.get();  // (zeroed)
      last_key_ = key;
    }
    (*page)[bit >> 6] |= std::uint64_t{1} << (bit & 63);
  }
  bool contains(const nlohmann::json* node) const {
    const auto [key, bit] = split(node);
    const Page* page = find(key);
    return page && ((*page)[bit >> 6] >> (bit & 63)) & 1;
  }

 private:
  static constexpr int kBits = 16;  ///< log2 of the bits per page
  using Page = std::array<std::uint64_t, (1 << kBits) / 64>;

  /// (page key, bit in the page) of a node
  static std::pair<std::uintptr_t, std::size_t> split(const nlohmann::json* node) {
    const std::uintptr_t unit = reinterpret_cast<std::uintptr_t>(node) >> 3;
    return {unit >> kBits, static_cast<std::size_t>(unit & ((1 << kBits) - 1))};
  }
  /// The page of `key`, nullptr if there is none yet.
  Page* find(std::uintptr_t key) const {
    if (last_ && last_key_ == key) return last_;
    const auto it = pages_.find(key);
    if (it == pages_.end()) return nullptr;
    last_key_ = key;
    return last_ = it->second.get();
  }

  std::unordered_map<std::uintptr_t, std::unique_ptr<Page>> pages_;
  mutable Page* last_ = nullptr;  ///< the page found last, and its key
  mutable std::uintptr_t last_key_ = 0;
};

/// The object or array holding each node it was told of: a flat map (open addressing,
/// linear probing), without an allocation per node.
class ParentMap {
 public:
  void insert(const nlohmann::json* node, const nlohmann::json* parent) {
    if (2 * (size_ + 1) > slots_.size()) grow();
    if (place(node, parent)) ++size_;
  }
  /// The parent of `node`, nullptr if unknown.
  const nlohmann::json* find(const nlohmann::json* node) const {
    if (slots_.empty()) return nullptr;
    for (std::size_t i = slot(node);; i = (i + 1) & (slots_.size() - 1)) {
      if (slots_[i].node == node) return slots_[i].parent;
      if (!slots_[i].node) return nullptr;
    }
  }

 private:
  struct Slot {
    const nlohmann::json* node;  ///< nullptr: free
    const nlohmann::json* parent;
  };
  std::size_t slot(const nlohmann::json* node) const {
    return static_cast<std::size_t>((reinterpret_cast<std::uintptr_t>(node) * 0x9E3779B97F4A7C15ull) >> shift_);
  }
  bool place(const nlohmann::json* node, const nlohmann::json* parent) {  // false if it is there already
    for (std::size_t i = slot(node);; i = (i + 1) & (slots_.size() - 1)) {
      if (slots_[i].node == node) return false;
      if (!slots_[i].node) {
        slots_[i] = {node, parent};
        return true;
      }
    }
  }
  void grow() {
    std::vector<Slot> old(std::max<std::size_t>(64, 2 * slots_.size()), Slot{nullptr, nullptr});
    old.swap(slots_);
    shift_ = 64;
    for (std::size_t n = slots_.size(); n > 1; n >>= 1) --shift_;
    for (const Slot& s : old) {
      if (s.node) place(s.node, s.parent);
    }
  }

  std::vector<Slot> slots_;  ///< size a power of two
  int shift_ = 64;           ///< 64 − log2(slots)
  std::size_t size_ = 0;
};

}  // namespace

struct JsonView::Log {
  std::string source;
  const nlohmann::json* root = nullptr;  ///< the node of the first view
  std::string root_path;                 ///< and its path
  NodeSet read;      ///< nodes handed out by an accessor
  NodeSet accepted;  ///< subtrees accepted unread (accept())
  /// the object or array holding each object and array handed out (what a path is made of)
  ParentMap parents;
  /// every key the loader asked an object for (given or not), in the order asked, for
  /// suggestions: (object, index in `keys`)
  std::vector<std::pair<const nlohmann::json*, std::uint32_t>> asked;
  std::vector<std::string> keys;                        ///< the keys ever asked for
  std::unordered_map<std::string, std::uint32_t> key_id;  ///< key → index in `keys`

  void ask(const nlohmann::json& object, const std::string& key) {
    auto it = key_id.find(key);
    if (it == key_id.end()) {
      it = key_id.emplace(key, static_cast<std::uint32_t>(keys.size())).first;
      keys.push_back(key);
    }
    if (asked.empty() || asked.back() != std::pair{&object, it->second}) asked.emplace_back(&object, it->second);
  }
  /// The keys asked of `object`, each once, in the order first asked.
  std::vector<std::string> asked_of(const nlohmann::json* object) const {
    std::vector<std::string> out;
    for (const auto& [node, id] : asked) {
      if (node == object && std::find(out.begin(), out.end(), keys[id]) == out.end()) out.push_back(keys[id]);
    }
    return out;
  }
  /// The path of `node`, held by `parent` (nullptr for the root): the root's path, then a
  /// step per member or element down to `node`.
  std::string path_of(const nlohmann::json* node, const nlohmann::json* parent) const;
};

namespace {

const char* type_name(const nlohmann::json& j) { return j.type_name(); }

bool is_identifier(const std::string& key) {
  if (key.empty() || !(std::isalpha(static_cast<unsigned char>(key[0])) || key[0] == '_')) return false;
  for (char c : key) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

/// A JSON string literal of `s`, cut to about `max` bytes, safe for any bytes.
std::string quoted(const std::string& s, std::size_t max) {
  const bool cut = s.size() > max;
  const nlohmann::json j = cut ? s.substr(0, max) : s;
  std::string out = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (cut) out.insert(out.size() - 1, "...");
  return out;
}

/// Appends a short form of `v` to `out`, stopping once `out` holds `budget` characters.
/// Each nesting level adds at least one character, so recursion is at most `budget` deep.
void describe_into(const nlohmann::json& v, std::string& out, std::size_t budget) {
  if (out.size() >= budget) return;
  if (v.is_string()) {
    out += quoted(v.get_ref<const std::string&>(), budget);
  } else if (v.is_array()) {
    out += '[';
    bool first = true;
    for (const auto& e : v) {
      if (out.size() >= budget) return;
      if (!first) out += ',';
      first = false;
      describe_into(e, out, budget);
    }
    out += ']';
  } else if (v.is_object()) {
    out += '{';
    bool first = true;
    for (const auto& [k, e] : v.items()) {
      if (out.size() >= budget) return;
      if (!first) out += ',';
      first = false;
      out += quoted(k, budget) + ':';
      describe_into(e, out, budget);
    }
    out += '}';
  } else {
    out += v.dump();
  }
}

}  // namespace

std::string describe(const nlohmann::json& value) {
  std::string text;
  describe_into(value, text, 41);
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

std::string json_path_key(const std::string& path, const std::string& key) {
  return is_identifier(key) ? path + "." + key : path + "[" + quoted(key, 60) + "]";
}

std::string JsonView::Log::path_of(const nlohmann::json* node, const nlohmann::json* parent) const {
  std::vector<const nlohmann::json*> chain{node};  // node, its parent, …, the root
  for (const nlohmann::json* p = parent; p;) {
    chain.push_back(p);
    if (p == root) break;
    const nlohmann::json* up = parents.find(p);
    CAFES_REQUIRE(up, "a view's ancestor was never handed out");
    p = up;
  }
  std::string path = root_path;
  for (std::size_t i = chain.size() - 1; i > 0; --i) {
    const nlohmann::json& holder = *chain[i];
    const nlohmann::json* const member = chain[i - 1];
    if (holder.is_array()) {
      path += "[" + std::to_string(member - holder.get_ref<const nlohmann::json::array_t&>().data()) + "]";
      continue;
    }
    for (auto it = holder.cbegin(); it != holder.cend(); ++it) {
      if (&*it == member) {
        path = json_path_key(path, it.key());
        break;
      }
    }
  }
  return path;
}

JsonView::JsonView(const nlohmann::json& json, std::string source, std::string path)
    : json_(&json), log_(std::make_shared<Log>()), parent_(nullptr) {
  log_->source = std::move(source);
  log_->root = &json;
  log_->root_path = std::move(path);
}

JsonView::JsonView(const nlohmann::json& json, std::shared_ptr<Log> log, const nlohmann::json* parent)
    : json_(&json), log_(std::move(log)), parent_(parent) {}

const std::string& JsonView::source() const { return log_->source; }

std::string JsonView::path() const { return log_->path_of(json_, parent_); }

std::string JsonView::where() const { return source().empty() ? path() : source() + ": " + path(); }

void JsonView::fail(const std::string& reason) const { throw InputError(where(), reason); }

JsonView JsonView::child(const nlohmann::json& value) const {
  log_->read.insert(&value);
  if (value.is_structured()) log_->parents.insert(&value, json_);
  return JsonView(value, log_, json_);
}

void JsonView::expect_object() const {
  if (!json_->is_object()) fail(std::string("expected an object, got ") + type_name(*json_));
}

void JsonView::expect_array() const {
  if (!json_->is_array()) fail(std::string("expected an array, got ") + type_name(*json_));
}

void JsonView::expect_format(const std::string& format) const {
  expect_object();
  const JsonView f = at("format");
  f.require(f.is_string() && f.json().get_ref<const std::string&>() == format,
            "expected \"" + format + "\", got " + describe(f.json()));
}

JsonView JsonView::at(const std::string& key) const {
  expect_object();
  log_->ask(*json_, key);
  const auto it = json_->find(key);
  if (it == json_->end() || it->is_null()) {
    if (it != json_->end()) log_->read.insert(&*it);
    // A required key that is missing is often a misspelt one that is present.
    std::vector<std::string> given;
    for (const auto& [k, v] : json_->items()) {
      if (!log_->read.contains(&v)) given.push_back(k);
    }
    std::string reason = "missing required field";
    for (const std::string& k : given) {
      if (closest_match(k, {key})) {
        reason += " (" + quoted(k, 60) + " is given: a misspelling?)";
        break;
      }
    }
    throw InputError(json_path_key(where(), key), reason);
  }
  return child(*it);
}

std::optional<JsonView> JsonView::find(const std::string& key) const {
  expect_object();
  log_->ask(*json_, key);
  const auto it = json_->find(key);
  if (it == json_->end()) return std::nullopt;
  log_->read.insert(&*it);
  if (it->is_null()) return std::nullopt;
  return child(*it);
}

JsonView JsonView::at(std::size_t index) const {
  expect_array();
  if (index >= json_->size()) fail("index " + std::to_string(index) + " out of range");
  return child((*json_)[index]);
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

void JsonView::accept(std::initializer_list<const char*> keys) const {
  expect_object();
  for (const char* key : keys) {
    log_->ask(*json_, key);
    const auto it = json_->find(key);
    if (it != json_->end()) log_->read.insert(&*it), log_->accepted.insert(&*it);
  }
}

void JsonView::expect_all_read() const {
  constexpr std::size_t kMaxListed = 20;
  std::vector<InputError::Problem> problems;
  std::size_t unlisted = 0;
  auto report = [&](std::string where, std::string reason) {
    if (problems.size() < kMaxListed) {
      problems.push_back({std::move(where), std::move(reason)});
    } else {
      ++unlisted;
    }
  };
  const std::string prefix = source().empty() ? "" : source() + ": ";
  // Depth-first, in document order, over an explicit stack of the open objects and arrays
  // (any depth; nothing kept per node). Paths are built only for what is reported.
  struct Open {
    const nlohmann::json* node;
    nlohmann::json::const_iterator next;  ///< its next member or element
    std::size_t index;                    ///< of `next`
    const std::string* key;               ///< the node's own place in its parent: member key,
    std::size_t at;                       ///< or (key null) element index
  };
  std::vector<Open> stack;
  auto open = [&](const nlohmann::json& node, const std::string* key, std::size_t at) {
    if (node.is_structured()) stack.push_back({&node, node.cbegin(), 0, key, at});
  };
  auto step = [](const std::string& p, const std::string* key, std::size_t at) {
    return key ? json_path_key(p, *key) : p + "[" + std::to_string(at) + "]";
  };
  std::string base;  // this node's path, once something is reported
  auto base_path = [&]() -> const std::string& {
    if (base.empty()) base = path();
    return base;
  };
  auto path_of = [&](const std::string* key, std::size_t at) {  // of the next child of the top
    std::string p = base_path();
    for (std::size_t i = 1; i < stack.size(); ++i) p = step(p, stack[i].key, stack[i].at);
    return step(p, key, at);
  };
  if (!log_->accepted.contains(json_)) open(*json_, nullptr, 0);
  while (!stack.empty()) {
    Open& top = stack.back();
    if (top.next == top.node->cend()) {
      stack.pop_back();
      continue;
    }
    const nlohmann::json& child = *top.next;
    const bool object = top.node->is_object();
    const std::string* key = object ? &top.next.key() : nullptr;
    const std::size_t at = top.index++;
    ++top.next;
    if (key && key->rfind("x-", 0) == 0) continue;
    if (!log_->read.contains(&child)) {
      if (problems.size() >= kMaxListed) {
        ++unlisted;  // (what report() would do: no need for the suggestion)
      } else if (!key) {
        report(prefix + path_of(key, at), "unexpected element (not part of the format here)");
      } else if (const auto near = closest_match(*key, log_->asked_of(top.node))) {
        report(prefix + path_of(key, at), "unknown key; did you mean " + quoted(*near, 60) + "?");
      } else {
        report(prefix + path_of(key, at),
               "unknown key (not part of the format here; prefix a key with \"x-\" to keep an annotation)");
      }
      continue;
    }
    if (!log_->accepted.contains(&child)) open(child, key, at);  // (may move `top`)
  }
  if (problems.empty()) return;
  if (unlisted > 0) problems.push_back({prefix + base_path(), "and " + std::to_string(unlisted) + " more unknown keys"});
  throw InputError(std::move(problems));
}

double JsonView::number() const {
  if (json_->is_string()) {
    const auto& s = json_->get_ref<const std::string&>();
    if (s == "NaN" || s == "nan" || s == "Infinity" || s == "-Infinity" || s == "inf") {
      fail("must be a finite number, got " + describe(*json_));
    }
  }
  // (the messages are built only when they are needed: numbers are read by the million)
  if (!json_->is_number()) fail(std::string("expected a number, got ") + type_name(*json_) + " " + describe(*json_));
  const double x = json_->get<double>();
  if (!std::isfinite(x)) fail("must be a finite number, got " + describe(*json_));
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
  if (std::floor(x) != x) fail("expected an integer, got " + describe(*json_));
  if (x < static_cast<double>(lo) || x > static_cast<double>(hi)) {
    std::ostringstream os;
    os << "must be an integer in [" << lo << ", " << hi << "], got " << x;
    fail(os.str());
  }
  return static_cast<long long>(x);
}

std::string JsonView::string() const {
  if (!json_->is_string()) fail(std::string("expected a string, got ") + type_name(*json_));
  return json_->get<std::string>();
}

std::string JsonView::nonempty_string() const {
  std::string s = string();
  if (s.empty()) fail("must not be empty");
  return s;
}

bool JsonView::boolean() const {
  if (!json_->is_boolean()) fail(std::string("expected true or false, got ") + type_name(*json_));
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

void JsonView::plausible(const PlausibleRange& range, const std::string& hint) const {
  check_plausible(number(), range, where(), hint);
}

void JsonView::plausible(const std::string& key, const PlausibleRange& range, const std::string& hint) const {
  if (const auto v = find(key)) v->plausible(range, hint);
}

// ---------------------------------------------------------------------------------------
// Reading documents

namespace {

/// Follows the parser's events to know the JSON path at every moment, and refuses
/// nesting beyond the depth limit and duplicate keys as they are read.
class ParseTracker {
 public:
  explicit ParseTracker(const std::string& source) : source_(source) {}

  /// An object or array starts.
  void start(bool object) {
    start_value();
    if (static_cast<double>(depth_ + 1) > limits::json_depth.max) {
      throw InputError(where(path()), "nested deeper than the limit " + std::string(limits::json_depth.name) +
                                          " = " + std::to_string(static_cast<int>(limits::json_depth.max)) +
                                          " levels (docs/limits.md)");
    }
    if (depth_ == stack_.size()) stack_.emplace_back();
    Frame& f = stack_[depth_++];  // (frames are reused: no allocation per object)
    f.object = object;
    f.index = 0;
    f.started = false;
    f.few.clear();
    f.many.clear();
  }
  /// A key of the object being read.
  void key(const std::string& key) {
    Frame& top = stack_[depth_ - 1];
    top.key = key;
    if (!top.add_key(key)) {
      throw InputError(where(path()), "duplicate key " + quoted(top.key, 60) +
                                          " (the object already has one; JSON readers disagree on which wins)");
    }
  }
  /// A value that is neither object nor array was read.
  void value() { start_value(); }
  /// The object or array being read ends.
  void end() { --depth_; }

  /// The path of the value being read now (the last one started) or, with `next`, of
  /// the value that comes next (where a token that failed to parse would go). Deep
  /// paths keep their first 12 steps.
  std::string path(bool next = false) const {
    std::string p = "$";
    for (std::size_t i = 0; i < depth_; ++i) {
      if (i == 12) return p + "... (" + std::to_string(depth_) + " levels deep)";
      const Frame& f = stack_[i];
      const bool last = i + 1 == depth_;
      if (f.object) {
        if (!f.few.empty()) p = json_path_key(p, f.key);
      } else if (next && last) {
        p += "[" + std::to_string(f.started ? f.index + 1 : 0) + "]";
      } else if (f.started) {
        p += "[" + std::to_string(f.index) + "]";
      }
    }
    return p;
  }
  std::string where(const std::string& path) const { return source_.empty() ? path : source_ + ": " + path; }

 private:
  struct Frame {
    bool object;
    std::string key;       ///< object: the key being read
    std::size_t index;     ///< array: the element being read
    bool started;          ///< array: an element has been started
    /// object: keys seen so far (the first few in a list, then all in a hash set)
    std::vector<std::string> few;
    std::unordered_set<std::string> many;
    /// false if the object has `k` already
    bool add_key(const std::string& k) {
      if (many.empty()) {
        if (std::find(few.begin(), few.end(), k) != few.end()) return false;
        if (few.size() < 16) {
          few.push_back(k);
          return true;
        }
        many.insert(few.begin(), few.end());
      }
      return many.insert(k).second;
    }
  };
  void start_value() {
    if (depth_ == 0 || stack_[depth_ - 1].object) return;
    Frame& top = stack_[depth_ - 1];
    if (top.started) {
      ++top.index;
    } else {
      top.started = true;
    }
  }

  const std::string& source_;
  std::vector<Frame> stack_;  ///< the open objects and arrays: the first depth_
  std::size_t depth_ = 0;
};

/// A stream buffer that reads from `read` and refuses to go past limits::input_bytes.
class BoundedInput : public std::streambuf {
 public:
  using Reader = std::function<std::streamsize(char*, std::streamsize)>;
  BoundedInput(Reader read, const std::string& source) : read_(std::move(read)), source_(source) {}

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    const std::streamsize n = read_(buffer_, sizeof buffer_);
    if (n <= 0) return traits_type::eof();
    // The parser would take a NUL byte for the end of the text and ignore what follows.
    if (const void* nul = std::memchr(buffer_, '\0', static_cast<std::size_t>(n))) {
      const double at = total_ + static_cast<double>(static_cast<const char*>(nul) - buffer_) + 1;
      throw InputError(source_, "not valid JSON: byte " + std::to_string(static_cast<long long>(at)) +
                                    " is a NUL character (binary data, not JSON text)");
    }
    total_ += static_cast<double>(n);
    if (total_ > limits::input_bytes.max) {
      throw InputError(source_, "larger than the limit " + std::string(limits::input_bytes.name) + " = " +
                                    std::to_string(static_cast<long long>(limits::input_bytes.max)) +
                                    " bytes (docs/limits.md)");
    }
    setg(buffer_, buffer_, buffer_ + n);
    return traits_type::to_int_type(*gptr());
  }

 private:
  Reader read_;
  const std::string& source_;
  double total_ = 0;
  char buffer_[1 << 16];
};

/// nlohmann's message without its "[json.exception.parse_error.101] " tag.
std::string untagged(const char* what) {
  std::string s = what;
  if (!s.empty() && s[0] == '[') {
    const auto end = s.find("] ");
    if (end != std::string::npos) s = s.substr(end + 2);
  }
  return s;
}

/// The parser's events, followed by the tracker and built into a document by nlohmann's own
/// DOM builder. (Its callback parser, the other way to see the events, scans the elements of
/// the enclosing array or object whenever an object ends: quadratic in a long array of
/// objects, seconds for a schedule of 10⁵ commands.)
class TrackedDom : public nlohmann::json_sax<nlohmann::json> {
 public:
  TrackedDom(nlohmann::json& root, ParseTracker& tracker) : dom_(root), tracker_(tracker) {}

  bool null() override {
    tracker_.value();
    return dom_.null();
  }
  bool boolean(bool b) override {
    tracker_.value();
    return dom_.boolean(b);
  }
  bool number_integer(number_integer_t i) override {
    tracker_.value();
    return dom_.number_integer(i);
  }
  bool number_unsigned(number_unsigned_t u) override {
    tracker_.value();
    return dom_.number_unsigned(u);
  }
  bool number_float(number_float_t x, const string_t& text) override {
    tracker_.value();
    return dom_.number_float(x, text);
  }
  bool string(string_t& s) override {
    tracker_.value();
    return dom_.string(s);
  }
  bool binary(binary_t& b) override {
    tracker_.value();
    return dom_.binary(b);
  }
  bool start_object(std::size_t n) override {
    tracker_.start(true);
    return dom_.start_object(n);
  }
  bool key(string_t& k) override {
    tracker_.key(k);
    return dom_.key(k);
  }
  bool end_object() override {
    tracker_.end();
    return dom_.end_object();
  }
  bool start_array(std::size_t n) override {
    tracker_.start(false);
    return dom_.start_array(n);
  }
  bool end_array() override {
    tracker_.end();
    return dom_.end_array();
  }
  /// Throws what the parser found, as its own type (a syntax error, or a number beyond a double).
  bool parse_error(std::size_t /*at*/, const std::string& /*token*/, const nlohmann::detail::exception& e) override {
    if (const auto* range = dynamic_cast<const nlohmann::json::out_of_range*>(&e)) throw *range;
    if (const auto* syntax = dynamic_cast<const nlohmann::json::parse_error*>(&e)) throw *syntax;
    throw InputError(tracker_.where(tracker_.path(true)), "not valid JSON: " + untagged(e.what()));
  }

 private:
  nlohmann::detail::json_sax_dom_parser<nlohmann::json> dom_;
  ParseTracker& tracker_;
};

nlohmann::json parse_stream(std::istream& in, const std::string& source) {
  ParseTracker tracker(source);
  try {
    nlohmann::json doc;
    TrackedDom sax(doc, tracker);
    nlohmann::json::sax_parse(in, &sax);
    return doc;
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(source, "not valid JSON: " + untagged(e.what()));
  } catch (const nlohmann::json::out_of_range& e) {
    // 406: a number the lexer read but cannot hold in a double
    std::string token = untagged(e.what());
    const auto q = token.find('\'');
    if (q != std::string::npos) {
      token = token.substr(q + 1);
      if (!token.empty() && token.back() == '\'') token.pop_back();
      if (token.size() > 40) token = token.substr(0, 37) + "...";
    }
    throw InputError(tracker.where(tracker.path(true)),
                     "the number " + token + " is beyond the range of a double (magnitude up to 1.8e308)");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source, "not valid JSON: " + untagged(e.what()));
  }
}

std::string errno_text(int err) {
  switch (err) {
    case ENOENT: return "no such file";
    case EACCES: return "permission denied";
    case ENOTDIR: return "a component of the path is not a directory";
    default: return std::strerror(err);
  }
}

}  // namespace

nlohmann::json parse_json(const std::string& text, const std::string& source) {
  std::size_t pos = 0;
  BoundedInput buf(
      [&](char* out, std::streamsize n) {
        const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(n), text.size() - pos);
        std::memcpy(out, text.data() + pos, k);
        pos += k;
        return static_cast<std::streamsize>(k);
      },
      source);
  std::istream in(&buf);
  return parse_stream(in, source);
}

nlohmann::json read_json_file(const std::string& path) {
  if (path == "-") {
    std::streambuf* cin = std::cin.rdbuf();
    BoundedInput buf([cin](char* out, std::streamsize n) { return cin->sgetn(out, n); }, path);
    std::istream in(&buf);
    return parse_stream(in, path);
  }
  if (path.empty()) throw InputError("\"\"", "no file name given");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path, "cannot open for reading: " + errno_text(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw InputError(path, "cannot read: " + errno_text(errno));
  if (S_ISDIR(st.st_mode)) throw InputError(path, "is a directory, not a JSON file");
  if (S_ISREG(st.st_mode)) limits::input_bytes.check(static_cast<double>(st.st_size), path);
  BoundedInput buf(
      [fd, &path](char* out, std::streamsize n) -> std::streamsize {
        while (true) {
          const ssize_t k = ::read(fd, out, static_cast<std::size_t>(n));
          if (k >= 0) return k;
          if (errno != EINTR) throw InputError(path, "cannot read: " + errno_text(errno));
        }
      },
      path);
  std::istream in(&buf);
  return parse_stream(in, path);
}

}  // namespace cafes
