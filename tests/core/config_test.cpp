// Config: typed access, defaults, ranges, errors, overrides, unknown keys, dump.
#include "core/config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.h"
#include "support/test_util.h"

namespace nerp {
namespace {

const char* kTrain = R"(
seed: 7
train:
  batch: 64
  lr: 0.01
  epochs: 3
  shuffle: yes
  optimiser: adagrad
  dims: [512, 256, 1]
  schedule: [0.5, 1e-3, 2]
  tags: [a, b]
model:
  encoder:
    hidden: 512
    levels: 3
)";

Config train_config() {
  return Config::parse(kTrain, "configs/train.yaml");
}

TEST(Config, TypedAccess) {
  const Config c = train_config();
  EXPECT_EQ(c.get_int("seed", 0), 7);
  EXPECT_EQ(c.get_int64("seed", 0), 7);
  EXPECT_EQ(c.get_int("train.batch", 1, 1, 4096), 64);
  EXPECT_DOUBLE_EQ(c.get_double("train.lr", 0.1, 0, 1), 0.01);
  EXPECT_DOUBLE_EQ(c.get_double("train.epochs", 0), 3.0);  // an integer is a valid double
  EXPECT_TRUE(c.get_bool("train.shuffle", false));
  EXPECT_EQ(c.get_string("train.optimiser", "sgd", {"sgd", "adagrad"}), "adagrad");
  EXPECT_EQ(c.get_int_list("train.dims", {}), (std::vector<int>{512, 256, 1}));
  EXPECT_EQ(c.get_double_list("train.schedule", {}), (std::vector<double>{0.5, 1e-3, 2}));
  EXPECT_EQ(c.get_string_list("train.tags", {}), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(c.require_int("model.encoder.hidden", 1, 4096), 512);
  EXPECT_TRUE(c.has("model.encoder"));
  EXPECT_FALSE(c.has("model.decoder"));
}

TEST(Config, DefaultsForAbsentKeys) {
  const Config c = train_config();
  EXPECT_EQ(c.get_int("train.workers", 2), 2);
  EXPECT_DOUBLE_EQ(c.get_double("train.clip", 1.5), 1.5);
  EXPECT_FALSE(c.get_bool("train.amp", false));
  EXPECT_EQ(c.get_string("train.name", "run"), "run");
  EXPECT_EQ(c.get_int_list("eval.seeds", {1, 2}), (std::vector<int>{1, 2}));
  EXPECT_EQ(Config().get_int("anything", 5), 5);
}

TEST(Config, ScalarsOfEveryKind) {
  const Config c = Config::parse(
      "a: -3\nb: +4\nc: 1e-3\nd: .inf\ne: .nan\nf: Off\ng: TRUE\nh: '12'\ni: \"x: y\"\nj: ''\n",
      "k.yaml");
  EXPECT_EQ(c.get_int("a", 0), -3);
  EXPECT_EQ(c.get_int("b", 0), 4);
  EXPECT_DOUBLE_EQ(c.get_double("c", 0), 1e-3);
  EXPECT_TRUE(std::isinf(c.get_double("d", 0)));
  EXPECT_ERROR_HAS(c.get_double("e", 0), "k.yaml: e: expected a number (not NaN), got .nan");
  EXPECT_FALSE(c.get_bool("f", true));
  EXPECT_TRUE(c.get_bool("g", false));
  EXPECT_EQ(c.get_int("h", 0), 12);  // quoting does not change what the text means
  EXPECT_EQ(c.get_string("i", ""), "x: y");
  EXPECT_EQ(c.get_string("j", "default"), "");
}

TEST(Config, WrongTypeNamesFileKeyAndValue) {
  const Config c = Config::parse(
      "train:\n  batch: abc\n  lr: fast\n  on: maybe\n  dims: 3\n"
      "  list: [1, x]\n  sub: {a: 1}\n  empty:\n  f: 2.5\n",
      "configs/train.yaml");
  EXPECT_ERROR_HAS(c.get_int("train.batch", 1),
                   "configs/train.yaml: train.batch: expected an integer, got 'abc'");
  EXPECT_ERROR_HAS(c.get_int("train.f", 1), "train.f: expected an integer, got '2.5'");
  EXPECT_ERROR_HAS(c.get_double("train.lr", 1), "train.lr: expected a number, got 'fast'");
  EXPECT_ERROR_HAS(c.get_bool("train.on", true), "train.on: expected true or false, got 'maybe'");
  EXPECT_ERROR_HAS(c.get_int_list("train.dims", {}), "train.dims: expected a list, got '3'");
  EXPECT_ERROR_HAS(c.get_int_list("train.list", {}), "train.list[1]: expected an integer, got 'x'");
  EXPECT_ERROR_HAS(c.get_int("train.sub", 0), "train.sub: expected an integer, got a section");
  EXPECT_ERROR_HAS(c.get_string("train.dims.x", ""), "train.dims.x", "'train.dims' is '3'");
  // An explicit empty value is a mistake, not a request for the default.
  EXPECT_ERROR_HAS(c.get_int("train.empty", 4), "train.empty: expected an integer, got an empty");
}

TEST(Config, RangesAndChoices) {
  const Config c =
      Config::parse("batch: 0\nlr: 1.5\nbig: 3000000000\nopt: adam\nd: [0.5, -1]\n", "t.yaml");
  EXPECT_ERROR_HAS(c.get_int("batch", 1, 1, 4096),
                   "t.yaml: batch: expected a value in [1, 4096], got 0");
  EXPECT_ERROR_HAS(c.require_int("batch", 1), "batch: expected a value >= 1, got 0");
  EXPECT_ERROR_HAS(c.get_double("lr", 0.1, 0, 1), "lr: expected a value in [0, 1], got 1.5");
  EXPECT_EQ(c.get_int64("big", 0), 3000000000LL);
  EXPECT_ERROR_HAS(c.get_int("big", 0), "big: expected a value in [-2147483648, 2147483647]");
  EXPECT_ERROR_HAS(c.get_string("opt", "sgd", {"sgd", "adagrad"}),
                   "opt: expected one of 'sgd', 'adagrad', got 'adam'");
  EXPECT_ERROR_HAS(c.get_double_list("d", {}, 0, 1), "d[1]: expected a value in [0, 1], got -1");
  EXPECT_EQ(c.get_int("batch", 1, 0, 0), 0);  // bounds are inclusive
}

TEST(Config, RequiredKeyMissing) {
  const Config c = train_config();
  EXPECT_ERROR_HAS(c.require_int("train.steps"),
                   "configs/train.yaml: train.steps: required key missing");
  EXPECT_ERROR_HAS(c.section("model").require_string("name"), "model.name: required key missing");
  EXPECT_ERROR_HAS(c.require_double_list("x.y"), "x.y: required key missing");
}

TEST(Config, SectionsShareUsedKeysAndUseFullPaths) {
  const Config c =
      Config::parse("train:\n  batch: 64\n  bathc: 32\nmodel:\n  hidden: 8\n", "t.yaml");
  const Config train = c.section("train");
  EXPECT_EQ(train.path(), "train");
  EXPECT_EQ(train.get_int("batch", 1), 64);
  EXPECT_ERROR_HAS(train.get_int("bathc", 1, 64, 128),
                   "t.yaml: train.bathc: expected a value in [64, 128]");
  const Config enc = c.section("model").section("encoder");  // absent: defaults only
  EXPECT_EQ(enc.get_int("levels", 3), 3);
  EXPECT_EQ(c.section("model").get_int("hidden", 0), 8);
  EXPECT_ERROR_HAS(c.section("train.batch"), "train.batch: expected a section", "got '64'");
  c.check_unknown_keys();  // bathc was read (and failed), so it is known
}

TEST(Config, UnknownKeyNamesTheFullPathAndFile) {
  const Config c = Config::parse(
      "train:\n  batch: 64\n  bathc: 32\nmodel:\n  encoder:\n    hidden: 8\n    levles: 3\n",
      "configs/train.yaml");
  EXPECT_EQ(c.section("train").get_int("batch", 1), 64);
  EXPECT_ERROR_HAS(c.check_unknown_keys(), "configs/train.yaml: unknown key 'train.bathc'",
                   "did you mean 'train.batch'");
  c.get_int("train.bathc", 0);
  Config enc = c.section("model").section("encoder");
  enc.get_int("hidden", 0);
  enc.get_int("levels", 3);
  EXPECT_ERROR_HAS(c.check_unknown_keys(), "unknown key 'model.encoder.levles'",
                   "did you mean 'model.encoder.levels'");
  // A section checks only its own keys.
  EXPECT_ERROR_HAS(enc.check_unknown_keys(), "'model.encoder.levles'");
  c.section("train").check_unknown_keys();
  enc.get_int("levles", 0);
  c.check_unknown_keys();
}

TEST(Config, UnreadSectionsAndListsAreUnknown) {
  const Config c = Config::parse("a: 1\nplan:\n  horizon: 4\nempty: {}\nl: [1, 2]\n", "t.yaml");
  c.get_int("a", 0);
  EXPECT_ERROR_HAS(c.check_unknown_keys(), "unknown key 'plan.horizon'");
  c.get_int("plan.horizon", 0);
  EXPECT_ERROR_HAS(c.check_unknown_keys(), "unknown key 'empty'");
  c.section("empty");
  EXPECT_ERROR_HAS(c.check_unknown_keys(), "unknown key 'l'");
  c.get_int_list("l", {});
  c.check_unknown_keys();
}

TEST(Config, OverridesChangeCreateAndValidate) {
  Config c = train_config();
  c.apply_override("train.batch=32");
  c.apply_override("train.lr=0.5");
  c.apply_override("train.dims=[1,2]");
  c.apply_override("train.optimiser=sgd");
  c.apply_override("eval.seeds=[3, 4, 5]");  // creates a new section
  c.apply_override(" train.epochs = 5");     // spaces around the key and value are ignored
  EXPECT_EQ(c.get_int("train.epochs", 0), 5);
  EXPECT_DOUBLE_EQ(c.get_double("train.lr", 0), 0.5);
  EXPECT_EQ(c.get_int_list("train.dims", {}), (std::vector<int>{1, 2}));
  EXPECT_EQ(c.get_string("train.optimiser", ""), "sgd");
  EXPECT_EQ(c.get_int_list("eval.seeds", {}), (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(c.get_int("train.batch", 0), 32);

  c.apply_override("train.batch=abc");
  EXPECT_ERROR_HAS(c.get_int("train.batch", 1), "train.batch: expected an integer, got 'abc'",
                   "(from command line override)");
}

TEST(Config, OverrideOfANewKeyIsCaughtAsUnknown) {
  Config c = Config::parse("train:\n  batch: 64\n", "configs/train.yaml");
  c.apply_override("train.bacth=128");
  c.get_int("train.batch", 1);
  EXPECT_ERROR_HAS(c.check_unknown_keys(), "configs/train.yaml: unknown key 'train.bacth'",
                   "(from command line override)", "did you mean 'train.batch'");
}

TEST(Config, MalformedOverrides) {
  Config c = Config::parse("train:\n  batch: 64\n", "t.yaml");
  EXPECT_ERROR_HAS(c.apply_override("train.batch"), "override 'train.batch'", "key.sub=value");
  EXPECT_ERROR_HAS(c.apply_override("=3"), "override '=3'", "invalid key");
  EXPECT_ERROR_HAS(c.apply_override("train..batch=3"), "invalid key 'train..batch'");
  EXPECT_ERROR_HAS(c.apply_override("train.batch="), "override 'train.batch='", "missing value");
  EXPECT_ERROR_HAS(c.apply_override("train.batch=[1, 2"), "override 'train.batch=[1, 2'",
                   "invalid YAML");
  EXPECT_ERROR_HAS(c.apply_override("train.batch.x=1"), "'train.batch' is '64', not a section");
  EXPECT_EQ(c.get_int("train.batch", 0), 64);  // failed overrides changed nothing
}

TEST(Config, OverridesDoNotWriteThroughYamlAliases) {
  Config c = Config::parse("base: &b {lr: 0.1}\nrun: *b\n", "t.yaml");
  c.apply_override("run.lr=0.2");
  EXPECT_DOUBLE_EQ(c.get_double("base.lr", 0), 0.1);
  EXPECT_DOUBLE_EQ(c.get_double("run.lr", 0), 0.2);
}

TEST(Config, SectionOverridesAreRelative) {
  Config c = train_config();
  Config train = c.section("train");
  train.apply_override("batch=8");
  EXPECT_EQ(c.get_int("train.batch", 0), 8);
}

TEST(Config, ParseErrorsNameFileAndLine) {
  EXPECT_ERROR_HAS(Config::parse("a: 1\nb: [1, 2\nc: 3\n", "bad.yaml"),
                   "bad.yaml:", "invalid YAML");
  const std::string msg = test::error_of([] { Config::parse("a: 1\n  b: 2\n", "bad.yaml"); });
  EXPECT_EQ(msg.rfind("bad.yaml:2:", 0), 0u) << msg;
  EXPECT_ERROR_HAS(Config::parse("a: 1\nb: 2\na: 3\n", "dup.yaml"),
                   "dup.yaml:3: duplicate key 'a'");
  EXPECT_ERROR_HAS(Config::parse("x:\n  a.b: 1\n", "dot.yaml"), "dot.yaml:2", "'x.a.b'");
  EXPECT_ERROR_HAS(Config::parse("- 1\n- 2\n", "list.yaml"), "list.yaml", "top level");
  EXPECT_EQ(Config::parse("", "empty.yaml").get_int("a", 1), 1);
}

TEST(Config, LoadFromFile) {
  test::ScratchDir dir;
  const std::string p = dir.file("c.yaml");
  atomic_write(p, std::string_view("train:\n  batch: x\n"));
  const Config c = Config::load(p);
  EXPECT_EQ(c.file(), p);
  EXPECT_ERROR_HAS(c.get_int("train.batch", 1), (p + ": train.batch: expected an integer").c_str());
  EXPECT_ERROR_HAS(Config::load(dir.file("missing.yaml")), "missing.yaml: cannot open");
}

TEST(Config, DumpRoundTripsWithOverridesAndDefaults) {
  Config c = train_config();
  c.apply_override("train.batch=32");
  c.apply_override("eval.name='my run: 2'");  // quoted, or YAML reads a map
  EXPECT_EQ(c.get_int("train.batch", 0), 32);
  EXPECT_DOUBLE_EQ(c.get_double("train.clip", 0.1), 0.1);  // default, recorded
  EXPECT_EQ(c.get_int_list("train.widths", {4, 5}), (std::vector<int>{4, 5}));
  EXPECT_EQ(c.get_string("model.encoder.act", "relu"), "relu");  // default in a present section
  EXPECT_TRUE(c.get_bool("eval.plot", true));

  const std::string text = c.dump();
  const Config d = Config::parse(text, "resolved.yaml");
  EXPECT_EQ(d.get_int("seed", 0), 7);
  EXPECT_EQ(d.get_int("train.batch", 0), 32);
  EXPECT_DOUBLE_EQ(d.get_double("train.lr", 0), 0.01);
  EXPECT_DOUBLE_EQ(d.require_double("train.clip"), 0.1);
  EXPECT_EQ(d.require_int_list("train.widths"), (std::vector<int>{4, 5}));
  EXPECT_EQ(d.require_int_list("train.dims"), (std::vector<int>{512, 256, 1}));
  EXPECT_EQ(d.require_string("model.encoder.act"), "relu");
  EXPECT_EQ(d.require_string("eval.name"), "my run: 2");
  EXPECT_TRUE(d.require_bool("eval.plot"));
  EXPECT_TRUE(d.require_bool("train.shuffle"));
  // Dumping the re-read config gives the same text: the format is stable.
  EXPECT_EQ(d.dump(), text);
  // A section dumps its own keys.
  EXPECT_EQ(Config::parse(c.section("model").dump()).require_int("encoder.hidden"), 512);
}

// ---- base: inheritance (issue 14, one source of truth per setting) ---------------------------

TEST(ConfigBase, TheChildWinsAndMapsMergeRecursively) {
  test::ScratchDir dir;
  std::filesystem::create_directories(dir.path() / "plan");
  atomic_write(dir.file("plan/base.yaml"),
               "seed: 1\nplanner:\n  n: 16\n  eps: 0.15\n  list: [1, 2]\nepisode:\n  h: 2k\n");
  atomic_write(dir.file("child.yaml"),
               "base: plan/base.yaml\ntable: t1\nplanner:\n  eps: 0.5\n  list: [3]\n");
  const Config c = Config::load(dir.file("child.yaml"));
  EXPECT_EQ(c.get_string("table", ""), "t1");
  EXPECT_EQ(c.get_int("seed", 0), 1);                                  // only in the base
  EXPECT_EQ(c.get_int("planner.n", 0), 16);                            // merged map, base's key
  EXPECT_DOUBLE_EQ(c.get_double("planner.eps", 0), 0.5);               // the child wins
  EXPECT_EQ(c.get_int_list("planner.list", {}), std::vector<int>{3});  // lists are replaced
  EXPECT_EQ(c.get_string("episode.h", ""), "2k");
  EXPECT_FALSE(c.has("base"));
  c.check_unknown_keys();
  // The child's keys first, in its order, then what only the base has.
  EXPECT_EQ(c.dump(),
            "table: t1\nplanner:\n  eps: 0.5\n  list: [3]\n  n: 16\nseed: 1\nepisode:\n  h: 2k\n");
}

TEST(ConfigBase, SectionsPicksKeysAndBasesChain) {
  test::ScratchDir dir;
  atomic_write(dir.file("a.yaml"), "x: 1\ny: {k: 2}\n");
  atomic_write(dir.file("b.yaml"), "base: a.yaml\ny: {j: 3}\nseed: 9\n");
  atomic_write(dir.file("c.yaml"), "base: {file: b.yaml, sections: [y]}\nz: 4\n");
  const Config c = Config::load(dir.file("c.yaml"));
  EXPECT_EQ(c.get_int("y.k", 0), 2);  // from a.yaml, through b.yaml
  EXPECT_EQ(c.get_int("y.j", 0), 3);
  EXPECT_FALSE(c.has("seed"));  // b.yaml's, not asked for
  EXPECT_FALSE(c.has("x"));
  // An unknown key inherited from a base is reported like one in the file.
  atomic_write(dir.file("d.yaml"), "base: b.yaml\n");
  const Config d = Config::load(dir.file("d.yaml"));
  (void)d.get_int("x", 0);
  (void)d.get_int("y.k", 0);
  (void)d.get_int("y.j", 0);
  EXPECT_ERROR_HAS(d.check_unknown_keys(), dir.file("d.yaml"), "unknown key 'seed'");
}

TEST(ConfigBase, MissingFilesCyclesAndBadFormsNameTheFile) {
  test::ScratchDir dir;
  atomic_write(dir.file("missing.yaml"), "base: nowhere.yaml\n");
  EXPECT_ERROR_HAS(Config::load(dir.file("missing.yaml")), dir.file("missing.yaml") + ": base",
                   "no such file", "nowhere.yaml");
  atomic_write(dir.file("p.yaml"), "base: q.yaml\n");
  atomic_write(dir.file("q.yaml"), "base: p.yaml\n");
  EXPECT_ERROR_HAS(Config::load(dir.file("p.yaml")), "base: the base files form a cycle",
                   "p.yaml -> ", "q.yaml -> ");
  atomic_write(dir.file("self.yaml"), "base: self.yaml\n");
  EXPECT_ERROR_HAS(Config::load(dir.file("self.yaml")), "cycle");
  atomic_write(dir.file("list.yaml"), "base: [a.yaml]\n");
  EXPECT_ERROR_HAS(Config::load(dir.file("list.yaml")), dir.file("list.yaml") + ": base",
                   "expected a file name");
  atomic_write(dir.file("a.yaml"), "x: 1\n");
  atomic_write(dir.file("sec.yaml"), "base: {file: a.yaml, sections: [planner]}\n");
  EXPECT_ERROR_HAS(Config::load(dir.file("sec.yaml")), "base.sections: 'planner' is not a key");
  atomic_write(dir.file("typo.yaml"), "base: {file: a.yaml, sectoins: [x]}\n");
  EXPECT_ERROR_HAS(Config::load(dir.file("typo.yaml")), "base.sectoins");
}

// A few hundred bytes of aliases that expand nine-fold per level (9^7 values) are refused in
// bounded time and memory, in a file and in an override; aliases that stay small still work.
TEST(Config, AliasBombsAndHugeFilesAreRefused) {
  std::string bomb = "a: &a [x, x, x, x, x, x, x, x, x]\n";
  for (char c = 'b'; c <= 'h'; ++c) {
    const char prev = static_cast<char>(c - 1);
    bomb += std::string(1, c) + ": &" + c + " [";
    for (int k = 0; k < 9; ++k) bomb += std::string(k ? ", " : "") + "*" + prev;
    bomb += "]\n";
  }
  EXPECT_LT(bomb.size(), 1000u);
  EXPECT_ERROR_HAS(Config::parse(bomb, "bomb.yaml"), "bomb.yaml", "alias");
  // Found by tests/fuzz/fuzz_config.cpp (tests/fuzz/corpus/config/slow-bomb.yaml): ~400k values,
  // under a million, took seconds to unshare. Two copies of a..e (2 x 9^5) are over the bound.
  std::string mid = bomb.substr(0, bomb.find("f:")) + "g: [*e, *e]\n";
  EXPECT_ERROR_HAS(Config::parse(mid, "mid.yaml"), "mid.yaml", "more than 100000 values");
  // The same in one override value: [&a [x, ...], &b [*a, ...], ..., [*h, ...]].
  std::string value = "[&a [x, x, x, x, x, x, x, x, x]";
  for (char c = 'b'; c <= 'i'; ++c) {
    const char prev = static_cast<char>(c - 1);
    value += std::string(", ") + (c < 'i' ? std::string("&") + c + " " : std::string()) + "[";
    for (int k = 0; k < 9; ++k) value += std::string(k ? ", " : "") + "*" + prev;
    value += "]";
  }
  value += "]";
  Config c = Config::parse("seed: 1\n", "small.yaml");
  EXPECT_ERROR_HAS(c.apply_override("x=" + value), "alias");
  const Config ok = Config::parse("base: &b {lr: 0.1}\ntrain: *b\n", "ok.yaml");
  EXPECT_DOUBLE_EQ(ok.get_double("train.lr", 0), 0.1);
  EXPECT_ERROR_HAS(Config::parse(std::string(17 << 20, ' '), "huge.yaml"), "huge.yaml", "at most");
  // Found by tests/fuzz/fuzz_config.cpp: an anchor redefined with an alias to itself makes a
  // node that contains itself; and brackets nested thousands deep overflow yaml-cpp's parser.
  EXPECT_ERROR_HAS(Config::parse("e: &e [1]\nf: &f [*e]\nf: &f [*e, *f, *f]\n", "self.yaml"),
                   "self.yaml");
  EXPECT_ERROR_HAS(
      Config::parse("a: " + std::string(5000, '[') + std::string(5000, ']') + "\n", "deep.yaml"),
      "deep.yaml", "nested deeper");
  EXPECT_ERROR_HAS(c.apply_override("x=" + std::string(5000, '[') + std::string(5000, ']')),
                   "nested deeper");
}

}  // namespace
}  // namespace nerp
