#include "train/collision_pairs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include "core/error.h"
#include "core/interrupt.h"
#include "core/progress.h"
#include "core/rng.h"
#include "sim/dataset_reader.h"
#include "sim/world.h"
#include "train/collision_pairs_file.h"

namespace nerp::train {
namespace {

constexpr int kDirections = 3;      // approach directions tried before a draw is given up
constexpr double kScanStep = 0.01;  // metres: outside-in steps looking for the contact
// Metres: bracket of the contact offset. Near and deep distances are computed exactly at the
// chosen pose, so the contact only needs to be good enough to shape the distribution.
constexpr double kContactBracket = 1e-3;
constexpr double kPi = 3.14159265358979323846;

// One pair's geometry in a view: object a is moved so that its base lies at b's base + s u.
class RayPlacer {
 public:
  RayPlacer(sim::World& world, int a, int b, double z, std::int64_t& queries)
      : world_(world), a_(a), b_(b), z_(z), pose_a_(world.pose(a)), queries_(queries) {
    from_ = pose_a_.translation().head<2>();
    centre_b_ = world.pose(b).translation().head<2>();
  }
  ~RayPlacer() { world_.set_pose(a_, pose_a_); }  // the view stays as it was
  RayPlacer(const RayPlacer&) = delete;
  RayPlacer& operator=(const RayPlacer&) = delete;

  Eigen::Vector3d translation(double s, const Eigen::Vector2d& u) const {
    const Eigen::Vector2d xy = centre_b_ + s * u - from_;
    return {xy.x(), xy.y(), z_};
  }
  // Signed distance with a translated by t, exact when |d| < bound (World::distance skips the
  // part pairs farther apart than that: the bound is what makes this query affordable).
  double distance(const Eigen::Vector3d& t, double bound) {
    move(t);
    ++queries_;
    return world_.distance(a_, b_, bound);
  }
  // Whether the signed distance with a translated by t is below `level`. World::collides with a
  // clearance stops at the first part pair below it, so deep overlaps of many-part shapes (mugs,
  // bowls) cost one GJK/EPA run instead of one per part pair.
  bool below(const Eigen::Vector3d& t, double level) {
    move(t);
    ++queries_;
    return world_.collides(a_, b_, level + sim::kContactTolerance);
  }
  bool collides(const Eigen::Vector3d& t) {
    move(t);
    ++queries_;
    return world_.collides(a_, b_);
  }

 private:
  void move(const Eigen::Vector3d& t) {
    Eigen::Isometry3d p = pose_a_;
    p.pretranslate(t);
    world_.set_pose(a_, p);
  }

  sim::World& world_;
  int a_, b_;
  double z_;
  Eigen::Isometry3d pose_a_;
  Eigen::Vector2d from_, centre_b_;
  std::int64_t& queries_;
};

// The contact offset along u: s_c with d(s_c) = 0 (within tol), the outermost crossing seen
// from outside. Samples from s_hi (footprints apart) inwards in kScanStep steps until one
// collides, then bisection. Free samples and colliding ones stop early in World::collides, so
// this avoids the deep overlaps of thin-walled shapes (bowls, mugs), where a query must visit
// every overlapping part pair. Nothing if no sample down to s = 0 collides (a nests in b).
std::optional<double> find_contact(RayPlacer& ray, const Eigen::Vector2d& u, double s_hi,
                                   double tol) {
  double hi = s_hi, lo = -1;
  for (double s = s_hi - kScanStep; lo < 0; s -= kScanStep) {
    s = std::max(s, 0.0);
    if (ray.below(ray.translation(s, u), 0))
      lo = s;
    else
      hi = s;
    if (s == 0) break;
  }
  if (lo < 0) return std::nullopt;
  while (hi - lo > 2 * tol) {
    const double mid = 0.5 * (lo + hi);
    (ray.below(ray.translation(mid, u), 0) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The offset s in [lo, hi] with d(s) = target, given d(lo) < target <= d(hi); |d(s) - target|
// <= tol since the signed distance is 1-Lipschitz in the translation.
double solve_between(RayPlacer& ray, const Eigen::Vector2d& u, double target, double lo, double hi,
                     double tol) {
  while (hi - lo > 2 * tol) {
    const double mid = 0.5 * (lo + hi);
    (ray.below(ray.translation(mid, u), target) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Near: the offset from contact along the ray, Laplace(0, near_scale) clipped to +-near_max
// (negative: into the other object). Far: the signed distance. Deep: the offset past contact.
double draw_amount(PairKind kind, const PairSamplingParams& p, Rng& rng) {
  switch (kind) {
    case PairKind::kNear: {
      const double sign = rng.bernoulli(0.5) ? -1.0 : 1.0;
      const double mag = -p.near_scale * std::log(1.0 - rng.uniform());  // Exp(1 / scale)
      return sign * std::min(mag, p.near_max);
    }
    case PairKind::kFar:
      return rng.uniform(p.far_min, p.far_max);
    case PairKind::kDeep:
      return rng.uniform(p.deep_min, p.deep_max);
  }
  return 0;
}

// Rows of observation `obs` per object: (K * P, 3) -> P. Throws on a malformed view.
int points_per_object(const sim::Observation& obs, std::int64_t problem, std::size_t index) {
  const int k = obs.num_objects();
  NERP_CHECK(k > 0 && obs.xyz.rows() % k == 0 && obs.xyz.cols() == 3,
             "problem " + std::to_string(problem) + " observation " + std::to_string(index) +
                 ": xyz " + shape_str(obs.xyz) + " is not " + std::to_string(k) +
                 " clouds of equal size");
  return static_cast<int>(obs.xyz.rows() / k);
}

}  // namespace

void PairSamplingParams::validate() const {
  auto need = [](bool ok, const std::string& what) { NERP_CHECK(ok, "pairs." + what); };
  need(pairs_per_problem >= 1, "pairs_per_problem: expected >= 1");
  need(views_per_problem >= 1, "views_per_problem: expected >= 1");
  need(pairs_per_contact >= 1, "pairs_per_contact: expected >= 1");
  need(near_fraction >= 0 && far_fraction >= 0 && near_fraction + far_fraction <= 1,
       "near_fraction, far_fraction: expected non-negative with a sum <= 1");
  need(near_scale > 0 && near_max > 0, "near_scale, near_max: expected > 0");
  need(far_min > 0 && far_min <= far_max, "far_min, far_max: expected 0 < far_min <= far_max");
  need(deep_min > 0 && deep_min <= deep_max, "deep_min, deep_max: expected 0 < min <= max");
  need(z_jitter >= 0, "z_jitter: expected >= 0");
  need(tolerance > 0 && tolerance <= 0.01, "tolerance: expected in (0, 0.01]");
}

std::int32_t PairSet::add_cloud(const CloudRef& ref, const Eigen::Ref<const MatT<float>>& cloud) {
  NERP_CHECK_SHAPE(
      cloud.rows() == points && cloud.cols() == 3,
      "PairSet::add_cloud: expected (" + std::to_string(points) + ", 3), got " + shape_str(cloud));
  refs.push_back(ref);
  for (Index i = 0; i < cloud.rows(); ++i)
    for (Index j = 0; j < 3; ++j) xyz.push_back(cloud(i, j));
  return static_cast<std::int32_t>(refs.size() - 1);
}

MatT<float> PairSet::moved_cloud(const CollisionPair& p) const {
  MatT<float> m = cloud(p.moved);  // (P, 3)
  m.rowwise() += p.translation.transpose();
  return m;
}

void PairSet::append(const PairSet& part) {
  if (part.refs.empty() && part.pairs.empty()) return;
  if (refs.empty()) points = part.points;
  NERP_CHECK(points == part.points, "PairSet::append: clouds of " + std::to_string(part.points) +
                                        " points into a set of " + std::to_string(points));
  const auto shift = static_cast<std::int32_t>(refs.size());
  refs.insert(refs.end(), part.refs.begin(), part.refs.end());
  xyz.insert(xyz.end(), part.xyz.begin(), part.xyz.end());
  for (CollisionPair p : part.pairs) {
    p.moved += shift;
    p.other += shift;
    pairs.push_back(p);
  }
}

void PairStats::add(const PairStats& o) {
  problems += o.problems;
  views += o.views;
  pairs += o.pairs;
  colliding += o.colliding;
  unreachable += o.unreachable;
  distance_queries += o.distance_queries;
  for (int k = 0; k < 3; ++k) by_kind[k] += o.by_kind[k];
}

std::vector<sim::PlanarPose> observation_poses(const sim::Problem& problem, std::size_t obs) {
  NERP_CHECK(obs < problem.observations.size(),
             "problem " + std::to_string(problem.index) + ": observation " + std::to_string(obs) +
                 " out of range (" + std::to_string(problem.observations.size()) + ")");
  const sim::Observation& o = problem.observations[obs];
  if (o.kind == sim::Observation::Kind::kTarget) return problem.scene.target;
  std::vector<sim::PlanarPose> poses = problem.scene.initial;
  if (o.kind == sim::Observation::Kind::kAfterStep) {
    NERP_CHECK(o.step >= 0 && static_cast<std::size_t>(o.step) < problem.steps.size(),
               "problem " + std::to_string(problem.index) + ": observation " + std::to_string(obs) +
                   " follows step " + std::to_string(o.step) + " of " +
                   std::to_string(problem.steps.size()));
    for (int k = 0; k <= o.step; ++k) {
      const sim::ExpertStep& s = problem.steps[static_cast<std::size_t>(k)];
      NERP_CHECK(s.object >= 0 && s.object < problem.scene.size(),
                 "problem " + std::to_string(problem.index) + ": step " + std::to_string(k) +
                     " moves object " + std::to_string(s.object));
      poses[static_cast<std::size_t>(s.object)] = s.to;
    }
  }
  return poses;
}

PairSet make_problem_pairs(const sim::Problem& problem, std::int64_t problem_row,
                           const PairSamplingParams& params, std::uint64_t seed, PairStats& stats) {
  stats.problems += 1;
  PairSet out;
  Rng rng = Rng(seed).split("pairs").split(static_cast<std::uint64_t>(problem.index));
  std::vector<std::size_t> views;  // observations with at least two seen objects
  for (std::size_t v = 0; v < problem.observations.size(); ++v)
    if (problem.observations[v].num_objects() >= 2) views.push_back(v);
  if (views.empty()) return out;
  rng.shuffle(views);
  views.resize(std::min<std::size_t>(views.size(), params.views_per_problem));
  std::sort(views.begin(), views.end());
  stats.views += static_cast<std::int64_t>(views.size());

  std::vector<sim::World> worlds;
  for (std::size_t v : views) {
    out.points = points_per_object(problem.observations[v], problem.index, v);
    worlds.push_back(sim::build_world(problem.scene, observation_poses(problem, v)));
  }
  std::map<std::pair<std::size_t, int>, std::int32_t> cloud_of;  // (view, slot) -> cloud
  auto cloud_index = [&](std::size_t vi, int slot) {
    const auto key = std::make_pair(vi, slot);
    auto it = cloud_of.find(key);
    if (it != cloud_of.end()) return it->second;
    const sim::Observation& o = problem.observations[views[vi]];
    const CloudRef ref{problem_row, static_cast<std::int32_t>(views[vi]), o.instance_ids[slot]};
    const std::int32_t c = out.add_cloud(ref, o.xyz.middleRows(slot * out.points, out.points));
    cloud_of.emplace(key, c);
    return c;
  };

  // Each draw: a view, an ordered pair of its objects, an approach direction and its contact,
  // then pairs_per_contact poses along that ray (the contact search is the costly part).
  int draws_left = params.pairs_per_problem;
  while (draws_left > 0) {
    const std::size_t vi = rng.below(views.size());
    const sim::Observation& o = problem.observations[views[vi]];
    const int k = o.num_objects();
    const int slot_a = static_cast<int>(rng.below(static_cast<std::uint64_t>(k)));
    int slot_b = static_cast<int>(rng.below(static_cast<std::uint64_t>(k - 1)));
    if (slot_b >= slot_a) ++slot_b;
    const double z = params.z_jitter * rng.uniform();
    // World id of object k is k + 1 = its instance id (build_world, oracle segmentation).
    const int a = o.instance_ids[slot_a], b = o.instance_ids[slot_b];
    NERP_CHECK(a >= 1 && a <= problem.scene.size() && b >= 1 && b <= problem.scene.size(),
               "problem " + std::to_string(problem.index) + ": instance id out of range");
    sim::World& world = worlds[vi];
    RayPlacer ray(world, a, b, z, stats.distance_queries);
    // a's base at b's base + s u; d(s) >= s - r_a - r_b, so at s_hi they are 1 mm apart.
    const double s_hi = world.shape(a).radius + world.shape(b).radius + 1e-3;
    std::optional<double> contact;
    Eigen::Vector2d u(1, 0);
    for (int attempt = 0; attempt < kDirections && !contact; ++attempt) {
      const double angle = rng.uniform(0, 2 * kPi);
      u = Eigen::Vector2d(std::cos(angle), std::sin(angle));
      contact = find_contact(ray, u, s_hi, kContactBracket / 2);
    }
    const int here = std::min(draws_left, params.pairs_per_contact);
    draws_left -= here;
    if (!contact) {
      stats.unreachable += here;
      continue;
    }
    for (int m = 0; m < here; ++m) {
      const double u_kind = rng.uniform();
      const PairKind kind = u_kind < params.near_fraction                         ? PairKind::kNear
                            : u_kind < params.near_fraction + params.far_fraction ? PairKind::kFar
                                                                                  : PairKind::kDeep;
      const double amount = draw_amount(kind, params, rng);
      Eigen::Vector3d t;
      double distance = 0;
      if (kind == PairKind::kFar) {
        // Bisection on the free side: d = amount within the tolerance.
        t = ray.translation(
            solve_between(ray, u, amount, *contact, s_hi + amount, params.tolerance), u);
        distance = amount;
      } else {
        // Near: |d| <= |offset| (1-Lipschitz), so the distances are at least as concentrated
        // at contact as the offsets. Deep: past contact by the offset, clipped at b's base.
        const double s = kind == PairKind::kNear ? std::max(*contact + amount, 0.0)
                                                 : std::max(*contact - amount, 0.0);
        t = ray.translation(s, u);
        // |d| <= |s - s_c| since d(s_c) = 0: a tight bound for the query.
        distance = ray.distance(t, std::min(std::abs(s - *contact) + 1e-3, kPairDistanceCap));
      }
      CollisionPair p;
      p.translation = t.cast<float>();
      p.distance = static_cast<float>(distance);
      // World::collides is distance < -kContactTolerance over the same part pairs, so the exact
      // distance of near and deep poses already holds the label; far poses ask for it.
      p.collides = kind == PairKind::kFar ? ray.collides(t) : distance < -sim::kContactTolerance;
      p.kind = kind;
      p.moved = cloud_index(vi, slot_a);
      p.other = cloud_index(vi, slot_b);
      out.pairs.push_back(p);
      stats.pairs += 1;
      stats.colliding += p.collides ? 1 : 0;
      stats.by_kind[static_cast<int>(kind)] += 1;
    }
  }
  return out;
}

std::vector<bool> validation_rows(std::int64_t rows, double val_fraction, std::uint64_t seed) {
  NERP_CHECK(val_fraction >= 0 && val_fraction < 1,
             "val_fraction must be in [0, 1), got " + std::to_string(val_fraction));
  // The same draw as load_split (train/dataset_samples.cpp), so that with one seed the core and
  // collision nets hold out the same problems.
  std::vector<std::int64_t> order(static_cast<std::size_t>(rows));
  for (std::int64_t i = 0; i < rows; ++i) order[static_cast<std::size_t>(i)] = i;
  Rng split = Rng(seed).split("split");
  split.shuffle(order);
  const auto n_val = static_cast<std::size_t>(val_fraction * static_cast<double>(rows));
  std::vector<bool> val(static_cast<std::size_t>(rows), false);
  for (std::size_t i = 0; i < n_val; ++i) val[static_cast<std::size_t>(order[i])] = true;
  return val;
}

std::map<std::string, std::string> describe(const PairSamplingParams& p, std::uint64_t seed,
                                            double val_fraction) {
  auto num = [](double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  return {{"pairs.pairs_per_problem", std::to_string(p.pairs_per_problem)},
          {"pairs.views_per_problem", std::to_string(p.views_per_problem)},
          {"pairs.pairs_per_contact", std::to_string(p.pairs_per_contact)},
          {"pairs.near_fraction", num(p.near_fraction)},
          {"pairs.far_fraction", num(p.far_fraction)},
          {"pairs.near_scale", num(p.near_scale)},
          {"pairs.near_max", num(p.near_max)},
          {"pairs.far_min", num(p.far_min)},
          {"pairs.far_max", num(p.far_max)},
          {"pairs.deep_min", num(p.deep_min)},
          {"pairs.deep_max", num(p.deep_max)},
          {"pairs.z_jitter", num(p.z_jitter)},
          {"pairs.tolerance", num(p.tolerance)},
          {"pairs.seed", std::to_string(seed)},
          {"pairs.val_fraction", num(val_fraction)}};
}

CollisionData generate_collision_pairs(const std::string& dir, const PairSamplingParams& params,
                                       double val_fraction, std::uint64_t seed, int threads,
                                       bool show_progress) {
  params.validate();
  sim::DatasetReader reader(dir);
  const std::int64_t n = reader.size();
  NERP_CHECK(n > 0, dir + ": the dataset holds no problems");
  const std::vector<bool> is_val = validation_rows(n, val_fraction, seed);
  CollisionData data;
  data.dataset_dir = dir;
  data.dataset_fingerprint = dataset_fingerprint(dir);
  data.params = describe(params, seed, val_fraction);

  const int workers =
      threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const std::int64_t chunk = 8 * static_cast<std::int64_t>(workers);
  ProgressBar bar("pairs", n);
  const bool was_quiet = ProgressBar::quiet();
  if (!show_progress) ProgressBar::set_quiet(true);
  for (std::int64_t first = 0; first < n && !data.interrupted; first += chunk) {
    const std::int64_t end = std::min(n, first + chunk);
    // HDF5 reads stay on this thread; the geometry runs on the workers.
    std::vector<sim::Problem> problems;
    for (std::int64_t i = first; i < end; ++i) problems.push_back(reader.load(i));
    std::vector<PairSet> parts(problems.size());
    std::vector<PairStats> part_stats(problems.size());
    std::exception_ptr error;
    std::mutex mu;
    auto work = [&](std::size_t w) {
      try {
        for (std::size_t j = w; j < problems.size(); j += static_cast<std::size_t>(workers)) {
          parts[j] = make_problem_pairs(problems[j], first + static_cast<std::int64_t>(j), params,
                                        seed, part_stats[j]);
          bar.tick();
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
      }
    };
    if (workers == 1) {
      work(0);
    } else {
      std::vector<std::thread> pool;
      for (int w = 0; w < workers; ++w) pool.emplace_back(work, static_cast<std::size_t>(w));
      for (auto& t : pool) t.join();
    }
    if (error) std::rethrow_exception(error);
    for (std::size_t j = 0; j < parts.size(); ++j) {
      (is_val[static_cast<std::size_t>(first) + j] ? data.val : data.train).append(parts[j]);
      data.stats.add(part_stats[j]);
    }
    bar.set_postfix(std::to_string(data.stats.pairs) + " pairs");
    if (interrupted()) data.interrupted = true;
  }
  bar.finish();
  if (!show_progress) ProgressBar::set_quiet(was_quiet);
  NERP_CHECK(data.interrupted || !data.train.pairs.empty(),
             dir + ": no training pair could be made from " + std::to_string(n) +
                 " problems (every view has fewer than two seen objects?)");
  return data;
}

}  // namespace nerp::train
