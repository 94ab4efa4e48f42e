#include "core/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <set>
#include <system_error>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/yaml_tree.h"

namespace nerp {

// Tree operations (lookups, overrides, emission) live in yaml_tree.h, which also explains the
// yaml-cpp traps they avoid.
struct Config::State {
  std::string file;
  YAML::Node root;                      // the map: file + overrides
  YAML::Node defaults;                  // the defaults getters fell back to, by path
  std::set<std::string> used;           // full paths read by a getter
  std::set<std::string> from_override;  // full paths set by apply_override
};

namespace {

using namespace yaml_tree;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Shortest text that reads back to the same double ("0.1", not "0.10000000000000001").
std::string double_text(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  // Keep it a float for YAML readers ("1" would read back as an int in Python).
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

// ---- scalar parsing: nullopt means "wrong type" -------------------------------------------

std::optional<std::int64_t> parse_int(std::string s) {
  if (!s.empty() && s[0] == '+') s.erase(0, 1);
  std::int64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<double> parse_double(std::string s) {
  const std::string l = lower(s);
  if (l == ".inf" || l == "+.inf") return std::numeric_limits<double>::infinity();
  if (l == "-.inf") return -std::numeric_limits<double>::infinity();
  if (l == ".nan") return std::numeric_limits<double>::quiet_NaN();
  if (!s.empty() && s[0] == '+') s.erase(0, 1);
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<bool> parse_bool(const std::string& s) {
  const std::string l = lower(s);
  if (l == "true" || l == "yes" || l == "on") return true;
  if (l == "false" || l == "no" || l == "off") return false;
  return std::nullopt;
}

// Numbers as a message shows them: "0.5", "1", "1e-06", "inf".
template <typename T>
std::string number_text(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  } else {
    return std::to_string(v);
  }
}

// "a value in [1, 4096]", "a value >= 1", ...; a bound equal to the getter's default ("open")
// is not a constraint the caller chose, so it is left out unless both are open.
template <typename T>
std::string range_text(T lo, T hi, bool open_lo, bool open_hi) {
  if (open_lo && !open_hi) return "a value <= " + number_text(hi);
  if (open_hi && !open_lo) return "a value >= " + number_text(lo);
  if (open_lo && open_hi && std::is_floating_point_v<T>) return "a number (not NaN)";
  return "a value in [" + number_text(lo) + ", " + number_text(hi) + "]";
}

// How one element type is read, checked and recorded as a default.
template <typename T>
struct Codec;

template <>
struct Codec<std::int64_t> {
  static constexpr const char* kWhat = "an integer";
  static std::optional<std::int64_t> parse(const std::string& s) { return parse_int(s); }
  static std::string text(std::int64_t v) { return std::to_string(v); }
};
template <>
struct Codec<double> {
  static constexpr const char* kWhat = "a number";
  static std::optional<double> parse(const std::string& s) { return parse_double(s); }
  static std::string text(double v) { return double_text(v); }
};
template <>
struct Codec<bool> {
  static constexpr const char* kWhat = "true or false";
  static std::optional<bool> parse(const std::string& s) { return parse_bool(s); }
  static std::string text(bool v) { return v ? "true" : "false"; }
};
template <>
struct Codec<std::string> {
  static constexpr const char* kWhat = "a string";
  static std::optional<std::string> parse(const std::string& s) { return s; }
  static std::string text(const std::string& v) { return v; }
};

// Constraint on one parsed element: returns "" if fine, else what was expected.
template <typename T>
using Check = std::function<std::string(const T&)>;

// `open_lo`/`open_hi` are the getter's default bounds (its type's limits).
template <typename T>
Check<T> in_range(T lo, T hi, T open_lo, T open_hi) {
  return [=](const T& v) {
    // Written so that NaN fails.
    return (v >= lo && v <= hi) ? std::string() : range_text(lo, hi, lo == open_lo, hi == open_hi);
  };
}
Check<std::int64_t> int_range(int lo, int hi) {
  return in_range<std::int64_t>(lo, hi, std::numeric_limits<int>::min(),
                                std::numeric_limits<int>::max());
}
Check<std::int64_t> int64_range(std::int64_t lo, std::int64_t hi) {
  return in_range(lo, hi, std::numeric_limits<std::int64_t>::min(),
                  std::numeric_limits<std::int64_t>::max());
}
Check<double> double_range(double lo, double hi) {
  return in_range(lo, hi, -std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity());
}

Check<std::string> one_of(const std::vector<std::string>& choices) {
  return [choices](const std::string& v) {
    if (choices.empty() || std::find(choices.begin(), choices.end(), v) != choices.end())
      return std::string();
    std::string s = "one of ";
    for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", '" : "'") + choices[i] + "'";
    return s;
  };
}

}  // namespace

// ---- the typed read, shared by every getter ---------------------------------------------------

namespace {

// Reads a scalar (or a list of them when `list` is set) at `key` under `cfg`.
class Reader {
 public:
  Reader(Config::State& s, const std::string& prefix, const std::string& key)
      : s_(s), full_(join(prefix, key)) {
    NERP_CHECK(!key.empty() && valid_parts(split_key(key)),
               where(s.file, full_) + ": invalid key (empty part)");
    s_.used.insert(full_);
    found_ = find(s_.root, split_key(full_));
    if (!found_.blocked.empty())
      fail("'" + found_.blocked + "' is " +
           describe(find(s_.root, split_key(found_.blocked)).node) + ", not a section");
  }

  bool present() const { return found_.found; }
  const YAML::Node& node() const { return found_.node; }

  [[noreturn]] void missing() const { fail("required key missing"); }

  [[noreturn]] void fail(const std::string& problem, const std::string& suffix = "") const {
    std::string origin;
    for (const std::string& p : s_.from_override)
      if (full_ == p || full_.rfind(p + ".", 0) == 0) origin = " (from command line override)";
    throw Error(where(s_.file, full_ + suffix) + ": " + problem + origin);
  }

  template <typename T>
  T scalar(const YAML::Node& n, const Check<T>& check, const std::string& suffix = "") const {
    if (!n.IsScalar())
      fail(std::string("expected ") + Codec<T>::kWhat + ", got " + describe(n), suffix);
    const std::optional<T> v = Codec<T>::parse(n.Scalar());
    if (!v) fail(std::string("expected ") + Codec<T>::kWhat + ", got " + describe(n), suffix);
    if (check) {
      const std::string expected = check(*v);
      // Numbers are shown bare ("got 0"), words quoted ("got 'adam'").
      const std::string got = std::is_same_v<T, std::string> ? "'" + n.Scalar() + "'" : n.Scalar();
      if (!expected.empty()) fail("expected " + expected + ", got " + got, suffix);
    }
    return *v;
  }

  template <typename T>
  std::vector<T> list(const Check<T>& check) const {
    const YAML::Node& n = found_.node;
    if (!n.IsSequence()) fail("expected a list, got " + describe(n));
    std::vector<T> out;
    for (std::size_t i = 0; i < n.size(); ++i)
      out.push_back(scalar<T>(n[i], check, "[" + std::to_string(i) + "]"));
    return out;
  }

  // Records the default a getter fell back to, so dump() writes the effective configuration.
  void record_default(const YAML::Node& value) const {
    if (!s_.defaults.IsDefined() || s_.defaults.IsNull())
      s_.defaults = YAML::Node(YAML::NodeType::Map);
    set_path(s_.defaults, split_key(full_), value);
  }
  template <typename T>
  void record_default_scalar(const T& v) const {
    YAML::Node n(Codec<T>::text(v));
    if (std::is_same_v<T, std::string>) n.SetTag("!");  // a string, whatever it looks like
    record_default(n);
  }
  template <typename T>
  void record_default_list(const std::vector<T>& v) const {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (const T& x : v) {
      YAML::Node item(Codec<T>::text(x));
      if (std::is_same_v<T, std::string>) item.SetTag("!");
      seq.push_back(item);
    }
    seq.SetStyle(YAML::EmitterStyle::Flow);
    record_default(seq);
  }

 private:
  Config::State& s_;
  std::string full_;
  Found found_;
};

template <typename T>
T get_scalar(Config::State& s, const std::string& prefix, const std::string& key,
             const std::optional<T>& def, const Check<T>& check) {
  Reader r(s, prefix, key);
  if (r.present()) return r.scalar<T>(r.node(), check);
  if (!def) r.missing();
  r.record_default_scalar(*def);
  return *def;
}

template <typename T>
std::vector<T> get_list(Config::State& s, const std::string& prefix, const std::string& key,
                        const std::optional<std::vector<T>>& def, const Check<T>& check) {
  Reader r(s, prefix, key);
  if (r.present()) return r.list<T>(check);
  if (!def) r.missing();
  r.record_default_list(*def);
  return *def;
}

template <typename To>
std::vector<To> narrow(const std::vector<std::int64_t>& v) {
  return std::vector<To>(v.begin(), v.end());  // already range-checked against To's bounds
}

// The file's map with its `base:` chain merged in: the child's keys first (in its order) and
// winning, maps merged recursively, then what only the base has. `chain` holds the files being
// loaded (outermost first, canonical paths) for the cycle error.
YAML::Node load_with_base(const std::string& path, std::vector<std::string>& chain) {
  namespace fs = std::filesystem;
  const std::string canon = fs::weakly_canonical(fs::absolute(path)).string();
  if (std::find(chain.begin(), chain.end(), canon) != chain.end()) {
    std::string cycle;
    for (const std::string& f : chain) cycle += f + " -> ";
    throw Error(path + ": base: the base files form a cycle: " + cycle + canon);
  }
  YAML::Node root = parse_map(read_file(path), path);
  const YAML::Node base = static_cast<const YAML::Node&>(root)["base"];
  if (!base.IsDefined()) return root;
  const std::string key = path + ": base";
  const std::string form = "expected a file name or {file: <name>, sections: [<section>, ...]}";
  std::string file;
  std::vector<std::string> sections;
  bool all_sections = true;
  if (base.IsScalar()) {
    file = base.Scalar();
  } else if (base.IsMap()) {
    for (const auto& kv : base) {
      const std::string k = kv.first.Scalar();
      if (k == "file" && kv.second.IsScalar()) {
        file = kv.second.Scalar();
      } else if (k == "sections" && kv.second.IsSequence()) {
        all_sections = false;
        for (const auto& item : kv.second) {
          if (!item.IsScalar()) throw Error(key + ".sections: " + form);
          sections.push_back(item.Scalar());
        }
      } else {
        throw Error(key + "." + k + ": " + form);
      }
    }
  }
  if (file.empty()) throw Error(key + ": " + form + ", got " + describe(base));
  // Relative to the including file, so that a config means the same from every directory.
  const fs::path target =
      fs::path(file).is_absolute() ? fs::path(file) : fs::path(path).parent_path() / file;
  if (!fs::is_regular_file(target))
    throw Error(key + ": no such file '" + target.string() + "' (relative to " + path + ")");
  chain.push_back(canon);
  YAML::Node parent = load_with_base(target.string(), chain);
  chain.pop_back();
  if (!all_sections) {
    YAML::Node kept(YAML::NodeType::Map);
    for (const std::string& sec : sections) {
      const YAML::Node n = static_cast<const YAML::Node&>(parent)[sec];
      if (!n.IsDefined())
        throw Error(key + ".sections: '" + sec + "' is not a key of " + target.string());
      kept[sec] = n;
    }
    parent = kept;
  }
  root.remove("base");
  merge_missing(root, parent);
  return root;
}

}  // namespace

// ---- Config ---------------------------------------------------------------------------------

Config::Config() : Config(std::make_shared<State>(), "") {
  state_->file = "(built-in defaults, no --config)";
  state_->root = YAML::Node(YAML::NodeType::Map);
}

Config::Config(std::shared_ptr<State> state, std::string prefix)
    : state_(std::move(state)), prefix_(std::move(prefix)) {}

Config Config::load(const std::string& path) {
  Config c;
  c.state_->file = path;
  std::vector<std::string> chain;
  c.state_->root = load_with_base(path, chain);
  return c;
}

Config Config::parse(const std::string& yaml, const std::string& name) {
  Config c;
  c.state_->file = name;
  c.state_->root = parse_map(yaml, name);
  return c;
}

const std::string& Config::file() const {
  return state_->file;
}

void Config::apply_override(const std::string& assignment) {
  const std::string what = state_->file + ": override '" + assignment + "'";
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos) throw Error(what + ": expected key.sub=value");
  std::string key = assignment.substr(0, eq);
  key.erase(0, key.find_first_not_of(" \t"));
  key.erase(key.find_last_not_of(" \t") + 1);
  const std::string value_text = assignment.substr(eq + 1);
  const Parts parts = split_key(join(prefix_, key));
  if (key.empty() || !valid_parts(parts)) throw Error(what + ": invalid key '" + key + "'");
  if (value_text.find_first_not_of(" \t") == std::string::npos)
    throw Error(what + ": missing value after '=' (write key=\"\" for an empty string)");
  YAML::Node value;
  try {
    value = load_bounded(value_text, what);
  } catch (const YAML::Exception& e) {
    throw Error(what + ": invalid YAML value: " + e.msg);
  }
  check_size(value, what);
  check_keys(what, value, join(prefix_, key));
  if (const auto blocked = set_path(state_->root, parts, unshare(value)))
    throw Error(what + ": '" + *blocked + "' is " +
                describe(find(state_->root, split_key(*blocked)).node) + ", not a section");
  state_->from_override.insert(join(prefix_, key));
}

bool Config::has(const std::string& key) const {
  return find(state_->root, split_key(join(prefix_, key))).found;
}

int Config::get_int(const std::string& key, int def, int lo, int hi) const {
  return static_cast<int>(get_scalar<std::int64_t>(*state_, prefix_, key, def, int_range(lo, hi)));
}
int Config::require_int(const std::string& key, int lo, int hi) const {
  return static_cast<int>(
      get_scalar<std::int64_t>(*state_, prefix_, key, std::nullopt, int_range(lo, hi)));
}
std::int64_t Config::get_int64(const std::string& key, std::int64_t def, std::int64_t lo,
                               std::int64_t hi) const {
  return get_scalar<std::int64_t>(*state_, prefix_, key, def, int64_range(lo, hi));
}
std::int64_t Config::require_int64(const std::string& key, std::int64_t lo, std::int64_t hi) const {
  return get_scalar<std::int64_t>(*state_, prefix_, key, std::nullopt, int64_range(lo, hi));
}
double Config::get_double(const std::string& key, double def, double lo, double hi) const {
  return get_scalar<double>(*state_, prefix_, key, def, double_range(lo, hi));
}
double Config::require_double(const std::string& key, double lo, double hi) const {
  return get_scalar<double>(*state_, prefix_, key, std::nullopt, double_range(lo, hi));
}
bool Config::get_bool(const std::string& key, bool def) const {
  return get_scalar<bool>(*state_, prefix_, key, def, nullptr);
}
bool Config::require_bool(const std::string& key) const {
  return get_scalar<bool>(*state_, prefix_, key, std::nullopt, nullptr);
}
std::string Config::get_string(const std::string& key, const std::string& def,
                               const std::vector<std::string>& choices) const {
  return get_scalar<std::string>(*state_, prefix_, key, def, one_of(choices));
}
std::string Config::require_string(const std::string& key,
                                   const std::vector<std::string>& choices) const {
  return get_scalar<std::string>(*state_, prefix_, key, std::nullopt, one_of(choices));
}
std::vector<int> Config::get_int_list(const std::string& key, const std::vector<int>& def, int lo,
                                      int hi) const {
  const std::vector<std::int64_t> d(def.begin(), def.end());
  return narrow<int>(get_list<std::int64_t>(*state_, prefix_, key, d, int_range(lo, hi)));
}
std::vector<int> Config::require_int_list(const std::string& key, int lo, int hi) const {
  return narrow<int>(
      get_list<std::int64_t>(*state_, prefix_, key, std::nullopt, int_range(lo, hi)));
}
std::vector<double> Config::get_double_list(const std::string& key, const std::vector<double>& def,
                                            double lo, double hi) const {
  return get_list<double>(*state_, prefix_, key, def, double_range(lo, hi));
}
std::vector<double> Config::require_double_list(const std::string& key, double lo,
                                                double hi) const {
  return get_list<double>(*state_, prefix_, key, std::nullopt, double_range(lo, hi));
}
std::vector<std::string> Config::get_string_list(const std::string& key,
                                                 const std::vector<std::string>& def) const {
  return get_list<std::string>(*state_, prefix_, key, def, nullptr);
}
std::vector<std::string> Config::require_string_list(const std::string& key) const {
  return get_list<std::string>(*state_, prefix_, key, std::nullopt, nullptr);
}

Config Config::section(const std::string& key) const {
  const std::string full = join(prefix_, key);
  const Parts parts = split_key(full);
  NERP_CHECK(!key.empty() && valid_parts(parts), where(file(), full) + ": invalid section name");
  const Found f = find(state_->root, parts);
  if (!f.blocked.empty())
    throw Error(where(file(), full) + ": '" + f.blocked + "' is not a section");
  if (f.found && !f.node.IsMap() && !f.node.IsNull())
    throw Error(where(file(), full) + ": expected a section (a map of keys), got " +
                describe(f.node));
  // An empty section ("model:" or "model: {}") is a leaf of the tree; asking for it reads it.
  state_->used.insert(full);
  return Config(state_, full);
}

void Config::check_unknown_keys() const {
  const State& s = *state_;
  const Found top = find(s.root, prefix_.empty() ? Parts{} : split_key(prefix_));
  if (!top.found) return;
  // Depth-first in file order; maps are walked, anything else (and an empty map) is a leaf.
  std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& n,
                                                                        const std::string& path) {
    if (n.IsMap() && n.size() > 0) {
      for (const auto& kv : n) walk(kv.second, join(path, kv.first.Scalar()));
      return;
    }
    if (path.empty() || s.used.count(path)) return;
    std::string msg = s.file + ": unknown key '" + path + "'";
    for (const std::string& p : s.from_override)
      if (path == p || path.rfind(p + ".", 0) == 0) {
        msg += " (from command line override)";
        break;
      }
    std::string best;
    std::size_t best_d = 3;
    for (const std::string& u : s.used) {
      const std::size_t d = edit_distance(path, u);
      if (d < best_d) {
        best_d = d;
        best = u;
      }
    }
    if (!best.empty()) msg += "; did you mean '" + best + "'?";
    throw Error(msg);
  };
  walk(top.node, prefix_);
}

std::string Config::dump() const {
  YAML::Node out = YAML::Clone(state_->root);
  if (state_->defaults.IsDefined() && state_->defaults.IsMap())
    merge_missing(out, state_->defaults);
  const Found f = find(out, prefix_.empty() ? Parts{} : split_key(prefix_));
  YAML::Emitter e;
  emit(e, f.found ? f.node : YAML::Node(YAML::NodeType::Map));
  std::string text = e.c_str();
  if (!text.empty() && text.back() != '\n') text += '\n';
  return text;
}

}  // namespace nerp
