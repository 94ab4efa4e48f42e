#include "core/yaml_tree.h"

#include <algorithm>
#include <set>

#include "core/error.h"

namespace nerp::yaml_tree {

Parts split_key(const std::string& key) {
  Parts parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

bool valid_parts(const Parts& parts) {
  return std::none_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); });
}

std::string join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : key.empty() ? prefix : prefix + "." + key;
}

std::string describe(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a section";
  return "an empty value";
}

Found find(const YAML::Node& root, const Parts& parts) {
  Found f;
  YAML::Node cur;
  cur.reset(root);
  std::string walked;
  for (const std::string& p : parts) {
    if (!cur.IsMap()) {
      if (cur.IsDefined() && !cur.IsNull()) f.blocked = walked;
      return f;
    }
    const YAML::Node& c = cur;
    const YAML::Node next = c[p];
    if (!next.IsDefined()) return f;
    cur.reset(next);
    walked = join(walked, p);
  }
  f.node.reset(cur);
  f.found = true;
  return f;
}

std::optional<std::string> set_path(YAML::Node& root, const Parts& parts, const YAML::Node& value) {
  YAML::Node cur;
  cur.reset(root);
  std::string walked;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = cur[parts[i]];
    walked = join(walked, parts[i]);
    if (!next.IsDefined() || next.IsNull()) next = YAML::Node(YAML::NodeType::Map);
    if (!next.IsMap()) return walked;
    cur.reset(next);
  }
  cur[parts.back()] = value;
  return std::nullopt;
}

// Rejects what yaml-cpp accepts but we cannot address by key: duplicate keys (yaml-cpp keeps
// both and lookups see only the first), non-scalar keys and keys containing '.'.
void check_keys(const std::string& file, const YAML::Node& n, const std::string& path) {
  if (!n.IsMap()) return;
  std::set<std::string> seen;
  for (const auto& kv : n) {
    const std::string at = file + ":" + std::to_string(kv.first.Mark().line + 1);
    if (!kv.first.IsScalar()) throw Error(at + ": key under '" + path + "' is not a plain name");
    const std::string key = kv.first.Scalar();
    const std::string full = join(path, key);
    if (key.empty() || key.find('.') != std::string::npos)
      throw Error(at + ": key '" + full + "': names may not be empty or contain '.'");
    if (!seen.insert(key).second) throw Error(at + ": duplicate key '" + full + "'");
    check_keys(file, kv.second, full);
  }
}

// A deep copy in which no two paths share a node. YAML aliases (*x) share nodes, and yaml-cpp's
// assignment writes through shared nodes, so without this an override of one key could change
// another.
YAML::Node unshare(const YAML::Node& n) {
  YAML::Node out;
  if (n.IsMap()) {
    out = YAML::Node(YAML::NodeType::Map);
    for (const auto& kv : n) out[kv.first.Scalar()] = unshare(kv.second);
  } else if (n.IsSequence()) {
    out = YAML::Node(YAML::NodeType::Sequence);
    for (const auto& child : n) out.push_back(unshare(child));
  } else if (n.IsScalar()) {
    out = YAML::Node(n.Scalar());
  } else {
    return YAML::Node(YAML::NodeType::Null);
  }
  out.SetTag(n.Tag());
  out.SetStyle(n.Style());
  return out;
}

namespace {

// Bounds on what a config may be. Configs are a few hundred nodes; the limits only stop a small
// file whose aliases expand without bound (a "billion laughs": nine aliases of nine aliases ...),
// which would otherwise take the memory of the machine when it is walked or unshared.
constexpr std::size_t kMaxTextBytes = std::size_t(16) << 20;
// 100k: the largest shipped config has ~500 values; at a million a 300-byte bomb of ~400k
// values was accepted and took seconds to unshare (found by tests/fuzz/fuzz_config.cpp).
constexpr std::size_t kMaxExpandedNodes = 100000;
// Nesting depth: configs nest a handful of levels. The walks below recurse, and an anchor
// redefined with an alias to itself ("f: &f [*f]", found by tests/fuzz/fuzz_config.cpp) makes
// yaml-cpp build a node that contains itself, which would recurse until the stack overflows.
constexpr int kMaxDepth = 100;

// Counts the nodes of the tree with aliases expanded, stopping at the limits.
void count_expanded(const YAML::Node& n, std::size_t& count, int depth, const std::string& name) {
  if (++count > kMaxExpandedNodes)
    throw Error(name + ": more than " + std::to_string(kMaxExpandedNodes) +
                " values once its aliases (*name) are expanded; a config is far smaller (an "
                "alias bomb?)");
  if (depth > kMaxDepth)
    throw Error(name + ": nested deeper than " + std::to_string(kMaxDepth) +
                " levels (or an alias that contains itself)");
  if (n.IsMap())
    for (const auto& kv : n) count_expanded(kv.second, count, depth + 1, name);
  else if (n.IsSequence())
    for (const auto& child : n) count_expanded(child, count, depth + 1, name);
}

// yaml-cpp's parser recurses once per open bracket of a flow collection ("[[[[..."), so text
// nested too deeply would overflow the stack before any tree exists to check. A conservative
// scan (brackets inside quotes count too; no config comes near the limit).
void check_flow_depth(const std::string& text, const std::string& name) {
  int depth = 0;
  for (const char c : text) {
    if (c == '[' || c == '{') {
      if (++depth > kMaxDepth)
        throw Error(name + ": brackets nested deeper than " + std::to_string(kMaxDepth) +
                    " levels");
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

}  // namespace

void check_size(const YAML::Node& n, const std::string& name) {
  std::size_t count = 0;
  count_expanded(n, count, 0, name);
}

YAML::Node load_bounded(const std::string& text, const std::string& name) {
  if (text.size() > kMaxTextBytes)
    throw Error(name + ": " + std::to_string(text.size()) + " bytes; a config may have at most " +
                std::to_string(kMaxTextBytes) + " bytes");
  check_flow_depth(text, name);
  return YAML::Load(text);
}

YAML::Node parse_map(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = load_bounded(text, name);
  } catch (const YAML::ParserException& e) {
    throw Error(name + ":" + std::to_string(e.mark.line + 1) + ":" +
                std::to_string(e.mark.column + 1) + ": invalid YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw Error(name + ": invalid YAML: " + e.what());
  }
  if (!root.IsDefined() || root.IsNull()) return YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap())
    throw Error(name + ": the top level must be a map of keys, got " + describe(root));
  check_size(root, name);
  check_keys(name, root, "");
  return unshare(root);
}

void merge_missing(YAML::Node base, const YAML::Node& extra) {
  for (const auto& kv : extra) {
    const std::string key = kv.first.Scalar();
    const YAML::Node& cbase = base;
    const YAML::Node have = cbase[key];
    if (!have.IsDefined())
      base[key] = YAML::Clone(kv.second);
    else if (have.IsMap() && kv.second.IsMap())
      merge_missing(have, kv.second);
  }
}

void emit(YAML::Emitter& e, const YAML::Node& n) {
  if (n.IsMap()) {
    e << (n.Style() == YAML::EmitterStyle::Flow ? YAML::Flow : YAML::Block) << YAML::BeginMap;
    for (const auto& kv : n) {
      e << YAML::Key << kv.first.Scalar() << YAML::Value;
      emit(e, kv.second);
    }
    e << YAML::EndMap;
  } else if (n.IsSequence()) {
    e << (n.Style() == YAML::EmitterStyle::Flow ? YAML::Flow : YAML::Block) << YAML::BeginSeq;
    for (const auto& child : n) emit(e, child);
    e << YAML::EndSeq;
  } else if (n.IsScalar()) {
    if (n.Tag() == "!") e << YAML::DoubleQuoted;
    e << n.Scalar();
  } else {
    e << YAML::Null;
  }
}

}  // namespace nerp::yaml_tree
