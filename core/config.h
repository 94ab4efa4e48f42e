#pragma once
// YAML configuration with typed, validated access and unknown-key detection.
//
// A Config is a YAML map (from a file, plus `key.sub=value` overrides from the command line)
// that the code reads through typed getters. Every getter records the key path it read, so that
// after all components have read their settings check_unknown_keys() can report any key nobody
// read — almost always a typo ("train.bathc") that would otherwise silently fall back to a
// default. Typical use:
//
//   Config cfg = Config::load(args.config);
//   for (const auto& o : args.overrides) cfg.apply_override(o);   // "train.batch=64"
//   Config train = cfg.section("train");
//   const int batch = train.get_int("batch", 64, 1, 4096);
//   ...
//   cfg.check_unknown_keys();                 // after every component has read its keys
//   atomic_write(out + "/config.yaml", cfg.dump());
//
// Keys are dotted paths through nested maps ("model.encoder.hidden"); key names themselves may
// not contain '.'. Lists are values (no indexing into them by key). Error messages have the
// form "<file>: <full.key.path>: <problem>", e.g.
//   "configs/train.yaml: train.batch: expected an integer, got 'abc'".
//
// A Config is a cheap handle: copies and section() views share one tree and one record of used
// keys. It is not thread-safe; read the configuration before starting worker threads.
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace nerp {

class Config {
 public:
  // An empty configuration (every getter returns its default), named "(built-in defaults, no
  // --config)" in messages: a command run without --config reads one.
  Config();

  // Parses a YAML file. A top-level `base:` key inherits another config file (as Hydra's
  // defaults do), so that a setting has one source of truth:
  //   base: ../plan/nerp.yaml                       # the whole file
  //   base: {file: ../plan/nerp.yaml, sections: [planner, episode]}   # only these keys
  // The path is relative to the including file; bases may have bases. The result is the base's
  // map with this file's merged over it: maps merge key by key (recursively), anything else
  // (scalars, lists) in this file replaces the base's value; this file's keys come first in
  // dump(), in its order, then the keys only the base has. `base` itself is not a key of the
  // result (dump() writes the resolved configuration). Messages name this file.
  //   requires: the file's top level is a map (or the file is empty).
  //   throws:   nerp::Error "<path>: cannot open: ..." or "<path>:<line>:<col>: invalid YAML: ..."
  //             (also for duplicate keys and non-scalar keys); "<path>: base: ..." for a
  //             malformed base, a missing base file, a section the base lacks, or a cycle.
  static Config load(const std::string& path);
  // Parses YAML text; `name` stands in for the file name in messages.
  static Config parse(const std::string& yaml, const std::string& name = "<string>");

  // Applies one command-line override "a.b.c=value", relative to this section. The value is
  // parsed as YAML, so "x=3", "x=0.5", "x=[1, 2]", "x=foo", "x={a: 1}" all work. Missing
  // intermediate sections are created; the key is remembered as coming from the command line.
  //   throws: nerp::Error naming the override text if it has no '=', an empty or malformed key,
  //           an empty or invalid YAML value, or a path through a non-map value.
  void apply_override(const std::string& assignment);

  // True if `key` exists (does not mark it as read).
  bool has(const std::string& key) const;

  // Typed getters. Each marks `key` as read. With a default: an absent key gives the default
  // (which dump() then records). The require_* forms have no default and throw
  // "<file>: <key>: required key missing". All throw nerp::Error naming file and full key path
  // when the value has the wrong type ("expected an integer, got 'abc'"), is out of range
  // ("expected a value in [1, 4096], got 0"; bounds inclusive) or is not an allowed choice.
  // An explicit null (`key:` with no value) is a wrong type, not "use the default".
  int get_int(const std::string& key, int def, int lo = std::numeric_limits<int>::min(),
              int hi = std::numeric_limits<int>::max()) const;
  int require_int(const std::string& key, int lo = std::numeric_limits<int>::min(),
                  int hi = std::numeric_limits<int>::max()) const;
  std::int64_t get_int64(const std::string& key, std::int64_t def,
                         std::int64_t lo = std::numeric_limits<std::int64_t>::min(),
                         std::int64_t hi = std::numeric_limits<std::int64_t>::max()) const;
  std::int64_t require_int64(const std::string& key,
                             std::int64_t lo = std::numeric_limits<std::int64_t>::min(),
                             std::int64_t hi = std::numeric_limits<std::int64_t>::max()) const;
  // Doubles accept integers ("3") and YAML's .inf/.nan spellings; NaN fails every range check.
  double get_double(const std::string& key, double def,
                    double lo = -std::numeric_limits<double>::infinity(),
                    double hi = std::numeric_limits<double>::infinity()) const;
  double require_double(const std::string& key,
                        double lo = -std::numeric_limits<double>::infinity(),
                        double hi = std::numeric_limits<double>::infinity()) const;
  // Booleans: true/false, yes/no, on/off (any case).
  bool get_bool(const std::string& key, bool def) const;
  bool require_bool(const std::string& key) const;
  // Any scalar is a string. A non-empty `choices` restricts the value ("expected one of ...").
  std::string get_string(const std::string& key, const std::string& def,
                         const std::vector<std::string>& choices = {}) const;
  std::string require_string(const std::string& key,
                             const std::vector<std::string>& choices = {}) const;
  // Lists ("[1, 2]" or block sequences); every element is type- and range-checked, and
  // errors name the element ("model.dims[2]: expected an integer, got 'x'").
  std::vector<int> get_int_list(const std::string& key, const std::vector<int>& def,
                                int lo = std::numeric_limits<int>::min(),
                                int hi = std::numeric_limits<int>::max()) const;
  std::vector<int> require_int_list(const std::string& key,
                                    int lo = std::numeric_limits<int>::min(),
                                    int hi = std::numeric_limits<int>::max()) const;
  std::vector<double> get_double_list(const std::string& key, const std::vector<double>& def,
                                      double lo = -std::numeric_limits<double>::infinity(),
                                      double hi = std::numeric_limits<double>::infinity()) const;
  std::vector<double> require_double_list(
      const std::string& key, double lo = -std::numeric_limits<double>::infinity(),
      double hi = std::numeric_limits<double>::infinity()) const;
  std::vector<std::string> get_string_list(const std::string& key,
                                           const std::vector<std::string>& def) const;
  std::vector<std::string> require_string_list(const std::string& key) const;

  // A view of the map at `key` (relative to this section); shares the tree and the used-key
  // record, and its messages use full paths. An absent key gives an empty section whose getters
  // return their defaults.
  //   throws: nerp::Error if `key` exists but is not a map.
  Config section(const std::string& key) const;

  // Throws nerp::Error for the first key (in file order, full dotted path) under this section
  // that exists but was never read: "<file>: unknown key 'train.bathc'", with
  // " (from command line override)" when an override created it and a "did you mean" hint when
  // a read key is one or two edits away. Call it after every component has read its keys.
  void check_unknown_keys() const;

  // The resolved configuration as YAML: the file, with overrides applied, plus every default a
  // getter fell back to. Parsing it back gives the same values. Written into run folders.
  std::string dump() const;

  // The file name used in messages, and this section's dotted path ("" at the top).
  const std::string& file() const;
  const std::string& path() const { return prefix_; }

  struct State;  // the shared tree and bookkeeping (config.cpp)

 private:
  Config(std::shared_ptr<State> state, std::string prefix);

  std::shared_ptr<State> state_;
  std::string prefix_;  // dotted path of this section, "" for the top level
};

}  // namespace nerp
