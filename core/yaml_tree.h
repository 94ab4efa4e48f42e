#pragma once
// Key-path operations on yaml-cpp trees, for Config (config.h); internal to core.
//
// yaml-cpp has two traps these functions keep out of Config: non-const operator[] inserts
// missing keys, and assigning one Node to another rewrites the node it referred to (and every
// alias of it). Lookups here go through const references and walk with reset(), which only
// rebinds a handle; trees are unshared on load so assignment never writes through an alias.
#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>
#include <vector>

namespace nerp::yaml_tree {

using Parts = std::vector<std::string>;  // "a.b.c" -> {"a", "b", "c"}

Parts split_key(const std::string& key);
bool valid_parts(const Parts& parts);  // no empty part ("a..b", ".a", "")
std::string join(const std::string& prefix, const std::string& key);  // "a" + "b" -> "a.b"

// What a value is, for "got ..." messages: "'abc'", "a list", "a section", "an empty value".
std::string describe(const YAML::Node& n);

struct Found {
  YAML::Node node;
  bool found = false;
  std::string blocked;  // the path prefix that exists but is not a map, if that stopped the walk
};
// The node at `parts` under `root`, without modifying the tree. Null maps count as empty.
Found find(const YAML::Node& root, const Parts& parts);

// root[parts] = value, creating maps on the way (a null value on the way becomes a map).
//   ensures: returns the path prefix that blocked it (exists, not a map) or nullopt on success.
std::optional<std::string> set_path(YAML::Node& root, const Parts& parts, const YAML::Node& value);

// Throws nerp::Error naming `name` when the tree, its aliases expanded, has more than 100,000
// values or nests deeper than 100 levels (a small file can expand without bound, and an alias
// can contain itself; nothing walks the tree before this check).
void check_size(const YAML::Node& n, const std::string& name);
// YAML::Load after refusing text over 16 MiB or with brackets nested over 100 deep (yaml-cpp's
// parser recurses per bracket). YAML::Exception passes through.
YAML::Node load_bounded(const std::string& text, const std::string& name);

// Parses YAML text whose top level must be a map (empty text gives an empty map), of at most
// 16 MiB and 100,000 values with its aliases expanded (check_size).
//   ensures: no node is shared (aliases are copied); keys are unique plain names without '.'.
//   throws:  nerp::Error "<name>:<line>:<col>: invalid YAML: ...", "<name>:<line>: duplicate
//            key 'a.b'", ...
YAML::Node parse_map(const std::string& text, const std::string& name);
// The same checks and unsharing for a value parsed elsewhere (an override's value);
// `name` and `path` prefix the messages.
void check_keys(const std::string& name, const YAML::Node& n, const std::string& path);
YAML::Node unshare(const YAML::Node& n);

// Adds what `extra` has and `base` lacks, recursively through maps; `base` wins.
void merge_missing(YAML::Node base, const YAML::Node& extra);

// Emits like `e << node`, except that scalars tagged "!" (quoted in the source, or string
// defaults) stay quoted: otherwise "yes" or '1.0' would come back as a bool or a float to a
// Python reader of a dumped config.
void emit(YAML::Emitter& e, const YAML::Node& n);

}  // namespace nerp::yaml_tree
