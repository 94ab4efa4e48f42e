#include "train/collision_pairs_file.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "core/safetensors.h"
#include "sim/dataset_reader.h"
#include "sim/sha256.h"

namespace nerp::train {
namespace {

namespace st = safetensors;

const std::map<std::string, std::int64_t PairStats::*> kStatFields = {
    {"stats.problems", &PairStats::problems},
    {"stats.views", &PairStats::views},
    {"stats.pairs", &PairStats::pairs},
    {"stats.colliding", &PairStats::colliding},
    {"stats.unreachable", &PairStats::unreachable},
    {"stats.distance_queries", &PairStats::distance_queries}};

void add_split(st::File& f, const std::string& name, const PairSet& s) {
  const auto c = static_cast<Index>(s.refs.size()), n = static_cast<Index>(s.pairs.size());
  MatD refs(c, 3);  // (C, 3)
  for (Index i = 0; i < c; ++i)
    refs.row(i) << static_cast<double>(s.refs[i].problem),
        static_cast<double>(s.refs[i].observation), static_cast<double>(s.refs[i].instance);
  MatD pairs(n, 3);  // (N, 3)
  Mat translation(n, 3), distance(n, 1);
  MatD collides(n, 1);
  for (Index i = 0; i < n; ++i) {
    const CollisionPair& p = s.pairs[static_cast<std::size_t>(i)];
    pairs.row(i) << static_cast<double>(p.moved), static_cast<double>(p.other),
        static_cast<double>(p.kind);
    translation.row(i) = p.translation.transpose();
    distance(i, 0) = p.distance;
    collides(i, 0) = p.collides ? 1 : 0;
  }
  f.tensors[name + ".cloud_refs"] = st::from_matrix(refs, {c, 3}, st::DType::I64);
  f.tensors[name + ".pairs"] = st::from_matrix(pairs, {n, 3}, st::DType::I32);
  f.tensors[name + ".translation"] = st::from_matrix(translation, {n, 3}, st::DType::F32);
  f.tensors[name + ".distance"] = st::from_matrix(distance, {n}, st::DType::F32);
  f.tensors[name + ".collides"] = st::from_matrix(collides, {n}, st::DType::U8);
}

const st::Tensor& tensor(const st::File& f, const std::string& name, const std::string& path,
                         std::size_t cols) {
  auto it = f.tensors.find(name);
  NERP_CHECK(it != f.tensors.end(), path + ": tensor '" + name + "' missing");
  const auto& shape = it->second.shape;
  const bool ok = cols == 0 ? shape.size() == 1
                            : shape.size() == 2 && shape[1] == static_cast<std::int64_t>(cols);
  NERP_CHECK(ok, path + ": tensor '" + name + "' has shape of rank " +
                     std::to_string(shape.size()) + ", expected " +
                     (cols == 0 ? std::string("(N)") : "(N, " + std::to_string(cols) + ")"));
  return it->second;
}

// The split's pairs and references; clouds are filled in by the caller.
PairSet read_split(const st::File& f, const std::string& name, const std::string& path,
                   int points) {
  PairSet s;
  s.points = points;
  const st::Tensor& r = tensor(f, name + ".cloud_refs", path, 3);
  const MatD refs = st::to_matrix<double>(r, r.shape[0], 3, name + ".cloud_refs");
  for (Index i = 0; i < refs.rows(); ++i)
    s.refs.push_back({static_cast<std::int64_t>(refs(i, 0)), static_cast<std::int32_t>(refs(i, 1)),
                      static_cast<std::int32_t>(refs(i, 2))});
  const st::Tensor& p = tensor(f, name + ".pairs", path, 3);
  const Index n = p.shape[0];
  const MatD idx = st::to_matrix<double>(p, n, 3, name + ".pairs");
  const Mat t =
      st::to_matrix<float>(tensor(f, name + ".translation", path, 3), n, 3, name + ".translation");
  const Mat d =
      st::to_matrix<float>(tensor(f, name + ".distance", path, 0), n, 1, name + ".distance");
  const MatD y =
      st::to_matrix<double>(tensor(f, name + ".collides", path, 0), n, 1, name + ".collides");
  const auto clouds = static_cast<double>(s.refs.size());
  for (Index i = 0; i < n; ++i) {
    NERP_CHECK(idx(i, 0) >= 0 && idx(i, 0) < clouds && idx(i, 1) >= 0 && idx(i, 1) < clouds &&
                   idx(i, 2) >= 0 && idx(i, 2) <= 2,
               path + ": " + name + ".pairs row " + std::to_string(i) +
                   " refers to a cloud or kind that does not exist");
    CollisionPair q;
    q.moved = static_cast<std::int32_t>(idx(i, 0));
    q.other = static_cast<std::int32_t>(idx(i, 1));
    q.kind = static_cast<PairKind>(static_cast<int>(idx(i, 2)));
    q.translation = t.row(i).transpose();
    q.distance = d(i, 0);
    q.collides = y(i, 0) != 0;
    s.pairs.push_back(q);
  }
  return s;
}

}  // namespace

std::string dataset_fingerprint(const std::string& dir) {
  return sim::sha256_file((std::filesystem::path(dir) / "manifest.json").string());
}

void save_pairs(const std::string& path, const CollisionData& data) {
  st::File f;
  f.metadata = data.params;
  f.metadata["format"] = kPairsFormat;
  f.metadata["nerp_version"] = version_string();
  f.metadata["points"] = std::to_string(data.train.points);
  f.metadata["dataset"] = data.dataset_dir;
  f.metadata["dataset_fingerprint"] = data.dataset_fingerprint;
  for (const auto& [key, field] : kStatFields) f.metadata[key] = std::to_string(data.stats.*field);
  for (int k = 0; k < 3; ++k)
    f.metadata["stats.by_kind" + std::to_string(k)] = std::to_string(data.stats.by_kind[k]);
  add_split(f, "train", data.train);
  add_split(f, "val", data.val);
  st::write(path, f);
}

CollisionData load_pairs(const std::string& path, const std::string& dataset_dir,
                         bool show_progress) {
  const st::File f = st::read(path);
  auto meta = [&](const std::string& key) -> const std::string& {
    auto it = f.metadata.find(key);
    NERP_CHECK(it != f.metadata.end(), path + ": metadata lacks '" + key + "'");
    return it->second;
  };
  NERP_CHECK(meta("format") == kPairsFormat,
             path + ": format '" + meta("format") + "', expected '" + kPairsFormat + "'");
  CollisionData data;
  data.dataset_dir = dataset_dir;
  data.dataset_fingerprint = meta("dataset_fingerprint");
  const std::string now = dataset_fingerprint(dataset_dir);
  NERP_CHECK(now == data.dataset_fingerprint,
             dataset_dir + "/manifest.json: not the dataset the pairs of " + path +
                 " were made from (" + meta("dataset") + ", manifest SHA-256 " +
                 data.dataset_fingerprint + "; this one has " + now + ")");
  for (const auto& [key, value] : f.metadata)
    if (key.rfind("pairs.", 0) == 0) data.params[key] = value;
  for (const auto& [key, field] : kStatFields) data.stats.*field = std::stoll(meta(key));
  for (int k = 0; k < 3; ++k)
    data.stats.by_kind[k] = std::stoll(meta("stats.by_kind" + std::to_string(k)));
  const int points = std::stoi(meta("points"));
  data.train = read_split(f, "train", path, points);
  data.val = read_split(f, "val", path, points);

  // Re-read the clouds, one dataset problem at a time, in row order.
  sim::DatasetReader reader(dataset_dir);
  std::map<std::int64_t, std::vector<std::pair<PairSet*, std::size_t>>> by_row;
  for (PairSet* s : {&data.train, &data.val}) {
    s->xyz.assign(s->refs.size() * static_cast<std::size_t>(points) * 3, 0.0f);
    for (std::size_t c = 0; c < s->refs.size(); ++c) by_row[s->refs[c].problem].push_back({s, c});
  }
  ProgressBar bar("clouds", static_cast<std::int64_t>(by_row.size()));
  const bool was_quiet = ProgressBar::quiet();
  if (!show_progress) ProgressBar::set_quiet(true);
  for (const auto& [row, uses] : by_row) {
    NERP_CHECK(row >= 0 && row < reader.size(),
               path + ": refers to dataset row " + std::to_string(row) + ", but " + dataset_dir +
                   " holds " + std::to_string(reader.size()) + " problems");
    const sim::Problem problem = reader.load(row);
    for (const auto& [set, c] : uses) {
      const CloudRef& ref = set->refs[c];
      NERP_CHECK(ref.observation >= 0 &&
                     static_cast<std::size_t>(ref.observation) < problem.observations.size(),
                 path + ": refers to observation " + std::to_string(ref.observation) +
                     " of dataset row " + std::to_string(row) + ", which has " +
                     std::to_string(problem.observations.size()));
      const sim::Observation& o = problem.observations[static_cast<std::size_t>(ref.observation)];
      const auto it = std::find(o.instance_ids.begin(), o.instance_ids.end(), ref.instance);
      NERP_CHECK(it != o.instance_ids.end() && o.xyz.rows() == o.num_objects() * points,
                 path + ": instance " + std::to_string(ref.instance) + " of dataset row " +
                     std::to_string(row) + " observation " + std::to_string(ref.observation) +
                     " is not a seen cloud of " + std::to_string(points) + " points");
      const Index slot = it - o.instance_ids.begin();
      const float* src = o.xyz.data() + slot * points * 3;
      std::copy(src, src + points * 3, set->xyz.data() + c * static_cast<std::size_t>(points) * 3);
    }
    bar.tick();
  }
  bar.finish();
  if (!show_progress) ProgressBar::set_quiet(was_quiet);
  return data;
}

}  // namespace nerp::train
