#include "plan/eval_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <optional>

#include "core/error.h"

namespace nerp::plan {
namespace {

// The keys of the map at `key`, in file order (Config reads values, not key lists).
std::vector<std::string> map_keys(const Config& c, const std::string& key) {
  if (!c.has(key)) return {};
  const YAML::Node n = YAML::Load(c.section(key).dump());
  std::vector<std::string> keys;
  if (n.IsMap())
    for (const auto& kv : n) keys.push_back(kv.first.as<std::string>());
  return keys;
}

std::string substitute(std::string s, const std::string& runs) {
  const std::string tag = "{runs}";
  for (std::size_t at; (at = s.find(tag)) != std::string::npos;) s.replace(at, tag.size(), runs);
  return s;
}

std::string default_title(const std::string& table) {
  if (table == "table1") return "Comparison between NeRP and classical baselines (paper Table I)";
  if (table == "table2") return "Generalization to different numbers of objects (paper Table II)";
  if (table == "table3") return "Ablations of NeRP's components (paper Table III)";
  if (table == "unseen") return "Unseen object families";
  return "Evaluation";
}

// A shared section (planner, episode) with one method's overrides, read on a copy so that the
// overrides cannot leak into other methods; messages keep the file and key names.
template <typename Read>
auto read_with_overrides(const Config& root, const std::string& section,
                         const std::vector<std::string>& overrides, const std::string& what,
                         Read read) {
  Config copy = Config::parse(root.dump(), root.file());
  Config sec = copy.section(section);
  for (const std::string& o : overrides) {
    try {
      sec.apply_override(o);
    } catch (const Error& e) {
      throw Error(what + ": '" + o + "': " + e.what());
    }
  }
  try {
    auto out = read(sec);
    sec.check_unknown_keys();
    return out;
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
}

// settings: {match_planner: true} (issue 15's matched baselines): the heuristic rule gets what
// NeRP's planner gets that is not learned, read from the shared planner section so that every
// value has one source: its collision test (threshold eps, margin, table margin), its stop
// tolerance as the goal tolerance, its storage search, its failed-move memory, and no action
// instead of a stop when nothing can be moved (as the planner's rejected steps). nullopt
// without the key; with it, no other key may be given (each would contradict the planner).
std::optional<HeuristicParams> matched_to_planner(const Config& root, const Config& settings,
                                                  const std::string& method) {
  if (!settings.has("match_planner") || !settings.get_bool("match_planner", false))
    return std::nullopt;
  const std::string key = where(root.file(), "methods." + method + ".settings");
  for (const std::string& k : map_keys(root, "methods." + method + ".settings"))
    NERP_CHECK(k == "match_planner", key + "." + k +
                                         ": set by match_planner from the planner section; "
                                         "remove it, or match_planner");
  const PlannerConfig p = read_with_overrides(root, "planner", {}, key, PlannerConfig::from_config);
  HeuristicParams h;
  h.goal_tolerance = p.stop_tolerance;
  h.collision_threshold = p.collision_threshold;
  h.collision_margin = p.collision_margin;
  h.table_margin = p.table_margin;
  h.storage_candidates = p.storage_candidates;
  h.storage_rounds = p.storage_rounds;
  h.failed_move_radius = p.failed_move_radius;
  h.no_action_retry = true;
  return h;
}

MethodSpec read_method(const Config& root, const std::string& name, const std::string& runs) {
  const Config m = root.section("methods").section(name);
  MethodSpec s;
  s.name = name;
  s.label = m.get_string("label", name);
  const std::string kind = m.require_string("policy", {"expert", "nerp", "heuristic", "random"});
  s.kind = kind == "expert"      ? PolicyKind::kExpert
           : kind == "nerp"      ? PolicyKind::kNerp
           : kind == "heuristic" ? PolicyKind::kHeuristic
                                 : PolicyKind::kRandom;
  s.paper = m.get_string("paper", "");
  // Read only when given, so that configs without it keep their resolved dump and fingerprint
  // (recorded episodes stay valid).
  if (m.has("executor")) s.executor = m.get_string("executor", s.executor, {"teleport", "panda"});
  const std::string key = where(root.file(), "methods." + name);
  // Read only when given (fingerprints of configs without it hold).
  if (m.has("mode"))
    s.paper_mode = m.get_string("mode", "shipped", {"shipped", "paper"}) == "paper";
  NERP_CHECK(!s.paper_mode || s.kind == PolicyKind::kNerp,
             key + ".mode: paper is a mode of NeRP's planner (policy nerp), not of " + kind);
  // Paper mode's overrides first, so that the method's own can still change any key.
  auto with_mode = [&](const std::vector<std::string>& mode, const std::vector<std::string>& own) {
    std::vector<std::string> all = s.paper_mode ? mode : std::vector<std::string>{};
    all.insert(all.end(), own.begin(), own.end());
    return all;
  };
  s.episode_overrides = m.get_string_list("episode_overrides", {});
  s.episode = read_with_overrides(root, "episode",
                                  with_mode(PaperMode::episode_overrides(), s.episode_overrides),
                                  key + ".episode_overrides", EpisodeParams::from_config);
  switch (s.kind) {
    case PolicyKind::kExpert:
      // The Panda grasps from the observed cloud, which the model-based expert does not look at.
      NERP_CHECK(s.executor != "panda", key +
                                            ".executor: panda needs a perception policy "
                                            "(nerp, heuristic, random), not expert");
      s.expert = ExpertPolicyParams::from_config(m.section("settings"));
      return s;
    case PolicyKind::kHeuristic:
      if (const auto matched = matched_to_planner(root, m.section("settings"), name))
        s.heuristic = *matched;
      else
        s.heuristic = HeuristicParams::from_config(m.section("settings"));
      break;
    case PolicyKind::kRandom:
      if (const auto matched = matched_to_planner(root, m.section("settings"), name)) {
        s.random.heuristic = *matched;
        s.random.n_rollouts =
            read_with_overrides(root, "planner", {}, key + ".settings", PlannerConfig::from_config)
                .n_rollouts;
      } else {
        s.random = RandomRolloutParams::from_config(m.section("settings"));
      }
      break;
    case PolicyKind::kNerp:
      s.model = substitute(m.require_string("model"), runs);
      if (m.has("train")) s.train = substitute(m.get_string("train", ""), runs);
      s.planner_overrides = m.get_string_list("planner_overrides", {});
      s.planner = read_with_overrides(
          root, "planner", with_mode(PaperMode::planner_overrides(), s.planner_overrides),
          key + ".planner_overrides", PlannerConfig::from_config);
      break;
  }
  s.collision = substitute(m.require_string("collision"), runs);
  s.geometric_gap = m.get_double("geometric_gap", s.geometric_gap, 0, 0.1);
  NERP_CHECK(!s.collision.empty(),
             key + ".collision: expected a collision-net run folder, geometric or none");
  if (s.kind == PolicyKind::kNerp && s.collision == "none")
    s.planner.collision = CollisionMode::kNone;
  return s;
}

}  // namespace

std::string to_string(PolicyKind kind) {
  switch (kind) {
    case PolicyKind::kExpert:
      return "expert";
    case PolicyKind::kNerp:
      return "nerp";
    case PolicyKind::kHeuristic:
      return "heuristic";
    case PolicyKind::kRandom:
      return "random";
  }
  return "?";
}

EvalConfig EvalConfig::load(const std::string& path, const std::vector<std::string>& overrides) {
  Config root = Config::load(path);
  for (const std::string& o : overrides) root.apply_override(o);
  EvalConfig c;
  c.file = path;
  c.table = root.get_string("table", c.table, {"table1", "table2", "table3", "unseen", "none"});
  c.title = root.get_string("title", default_title(c.table));
  c.runs = root.get_string("runs", c.runs);
  c.problems = root.get_int64("problems", c.problems, 1, 10000000);
  const std::vector<int> seeds = root.get_int_list("seeds", {1, 2, 3}, 0);
  NERP_CHECK(!seeds.empty(), where(path, "seeds") + ": expected at least one seed");
  c.seeds.assign(seeds.begin(), seeds.end());
  for (std::size_t a = 0; a < seeds.size(); ++a)
    for (std::size_t b = a + 1; b < seeds.size(); ++b)
      NERP_CHECK(seeds[a] != seeds[b],
                 where(path, "seeds") + ": seed " + std::to_string(seeds[a]) + " is repeated");

  c.episode = EpisodeParams::from_config(root.section("episode"));
  c.teleport = TeleportParams::from_config(root.section("teleport"));
  const double primary = root.get_double("primary_threshold", c.episode.thresholds.front(), 0, 10);
  const auto at = std::find(c.episode.thresholds.begin(), c.episode.thresholds.end(), primary);
  NERP_CHECK(at != c.episode.thresholds.end(), where(path, "primary_threshold") + ": " +
                                                   std::to_string(primary) +
                                                   " is not one of episode.thresholds");
  c.primary_threshold = static_cast<int>(at - c.episode.thresholds.begin());
  // Read (and so validate) the shared planner section even when no method is NeRP.
  (void)PlannerConfig::from_config(root.section("planner"));

  for (const std::string& name : map_keys(root, "problem_sets")) {
    const Config s = root.section("problem_sets").section(name);
    ProblemSetSpec p;
    p.name = name;
    p.label = s.get_string("label", name);
    p.data = substitute(s.require_string("data"), c.runs);
    p.datagen = substitute(s.get_string("datagen", ""), c.runs);
    p.paper = s.get_string("paper", "");
    // Read only when given, so that configs without it keep their fingerprint.
    if (s.has("split")) p.split = s.get_string("split", "", {"validation", "test"});
    c.problem_sets.push_back(p);
  }
  NERP_CHECK(!c.problem_sets.empty(), where(path, "problem_sets") + ": expected at least one");

  const std::vector<std::string> names = map_keys(root, "methods");
  NERP_CHECK(!names.empty(), where(path, "methods") + ": expected at least one");
  std::vector<MethodSpec> all;
  bool panda = root.has("panda");
  for (const std::string& name : names) {
    all.push_back(read_method(root, name, c.runs));
    panda = panda || all.back().executor == "panda";
    NERP_CHECK(all.back().episode.thresholds == c.episode.thresholds,
               where(path, "methods." + name + ".episode_overrides") +
                   ": thresholds are shared by every row; change episode.thresholds instead");
  }
  // Like `executor`: only read when used or given, so older configs' fingerprints hold.
  if (panda) c.panda = PandaExecutorParams::from_config(root.section("panda"));
  for (MethodSpec& m : all) {
    if (m.executor != "panda") continue;
    const Config spec = root.section("methods").section(m.name);
    if (spec.has("panda_overrides"))
      m.panda_overrides = spec.get_string_list("panda_overrides", {});
    m.panda = m.panda_overrides.empty()
                  ? c.panda
                  : read_with_overrides(root, "panda", m.panda_overrides,
                                        where(path, "methods." + m.name + ".panda_overrides"),
                                        PandaExecutorParams::from_config);
  }
  const std::vector<std::string> only = root.get_string_list("only", {});
  for (const std::string& o : only) {
    std::string known;
    for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
    NERP_CHECK(std::find(names.begin(), names.end(), o) != names.end(),
               where(path, "only") + ": no method '" + o + "' (methods: " + known + ")");
  }
  for (MethodSpec& m : all)
    if (only.empty() || std::find(only.begin(), only.end(), m.name) != only.end())
      c.methods.push_back(std::move(m));

  root.check_unknown_keys();
  c.resolved = root.dump();
  c.fingerprint = eval_fingerprint(c.resolved);
  return c;
}

namespace {

// The node with every map's keys in sorted order, recursively: a fingerprint compares what a
// configuration says, not the order its files (and `base:` chains) list it in.
YAML::Node sorted_keys(const YAML::Node& n) {
  if (n.IsMap()) {
    std::vector<std::string> keys;
    for (const auto& kv : n) keys.push_back(kv.first.Scalar());
    std::sort(keys.begin(), keys.end());
    YAML::Node out(YAML::NodeType::Map);
    for (const std::string& k : keys) out[k] = sorted_keys(n[k]);
    return out;
  }
  if (n.IsSequence()) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (const auto& item : n) out.push_back(sorted_keys(item));
    return out;
  }
  return YAML::Clone(n);
}

}  // namespace

std::string eval_fingerprint(const std::string& yaml) {
  YAML::Node fp = YAML::Load(yaml);
  fp.remove("problems");
  fp.remove("only");
  fp.remove("seeds");
  YAML::Emitter e;
  e << sorted_keys(fp);
  return e.c_str();
}

bool same_evaluation(const std::string& recorded, const std::string& fingerprint) {
  YAML::Node a = YAML::Load(eval_fingerprint(recorded));
  YAML::Node b = YAML::Load(eval_fingerprint(fingerprint));
  // Episodes are keyed by method name: a method only one side has changes no recorded episode.
  for (YAML::Node* x : {&a, &b}) {
    const YAML::Node other = x == &a ? b : a;
    YAML::Node methods = (*x)["methods"];
    if (!methods.IsMap() || !other["methods"].IsMap()) continue;
    std::vector<std::string> drop;
    for (const auto& kv : methods)
      if (!other["methods"][kv.first.Scalar()].IsDefined()) drop.push_back(kv.first.Scalar());
    for (const std::string& k : drop) methods.remove(k);
  }
  YAML::Emitter ea, eb;
  ea << a;
  eb << b;
  return std::string(ea.c_str()) == eb.c_str();
}

std::string union_fingerprint(const std::string& recorded, const std::string& fingerprint) {
  YAML::Node a = YAML::Load(eval_fingerprint(recorded));
  YAML::Node b = YAML::Load(eval_fingerprint(fingerprint));
  if (a["methods"].IsMap() && b["methods"].IsMap())
    for (const auto& kv : a["methods"])
      if (!b["methods"][kv.first.Scalar()].IsDefined()) b["methods"][kv.first.Scalar()] = kv.second;
  YAML::Emitter e;
  e << sorted_keys(b);
  return e.c_str();
}

}  // namespace nerp::plan
