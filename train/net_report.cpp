#include "train/net_report.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/png.h"
#include "core/progress.h"
#include "core/rng.h"
#include "core/stats.h"
#include "sim/dataset_reader.h"
#include "train/collate.h"
#include "train/metrics.h"

namespace nerp::train {
namespace {

constexpr double kPi = 3.14159265358979323846;

double xy_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - b).norm();
}
Eigen::Vector2d xy(const sim::PlanarPose& p) {
  return {p.x, p.y};
}

// The scene's poses before expert step `k` (initial, then every earlier step's destination).
std::vector<sim::PlanarPose> poses_before(const sim::Problem& p, int k) {
  std::vector<sim::PlanarPose> poses = p.scene.initial;
  for (int s = 0; s < k; ++s) poses[p.steps[s].object] = p.steps[s].to;
  return poses;
}

}  // namespace

std::vector<bool> expert_valid_picks(const sim::Problem& p, int k, double at_goal) {
  NERP_CHECK(k >= 0 && k <= static_cast<int>(p.steps.size()),
             "expert_valid_picks: step " + std::to_string(k) + " of a problem with " +
                 std::to_string(p.steps.size()) + " steps");
  const std::vector<sim::PlanarPose> now = poses_before(p, k);
  const int n = p.scene.size();
  auto radius = [&](int o) { return p.scene.shapes[o].radius; };
  auto done = [&](int o) { return xy_distance(xy(now[o]), xy(p.scene.target[o])) <= at_goal; };
  auto on_goal_of = [&](int j, int i) {  // j's footprint overlaps i's goal
    return j != i && xy_distance(xy(now[j]), xy(p.scene.target[i])) < radius(i) + radius(j);
  };
  std::vector<bool> valid(static_cast<std::size_t>(n), false);
  for (int i = 0; i < n; ++i) {
    if (done(i)) continue;
    bool free = true;
    for (int j = 0; j < n; ++j)
      if (on_goal_of(j, i)) {
        free = false;
        valid[static_cast<std::size_t>(j)] = true;
      }
    if (free) valid[static_cast<std::size_t>(i)] = true;
  }
  return valid;
}

namespace {

// Where a storage sample's objects are: as the planner sees them (the nodes' observed current
// and target positions) or in the world (the true poses before the expert's step). xy, table
// frame; index j is node j.
struct Spots {
  std::vector<Eigen::Vector2d> now, target;
};
Spots observed_spots(const CoreSample& s) {
  Spots o;
  for (Index j = 0; j < s.nodes.rows(); ++j) {
    o.now.emplace_back(s.nodes(j, 0), s.nodes(j, 1));
    o.target.emplace_back(s.nodes(j, 3), s.nodes(j, 4));
  }
  return o;
}
Spots true_spots(const sim::Problem& p, const CoreSample& s) {
  const std::vector<sim::PlanarPose> now = poses_before(p, s.step);
  Spots t;
  for (const int o : s.objects) {
    t.now.push_back(xy(now[static_cast<std::size_t>(o)]));
    t.target.push_back(xy(p.scene.target[static_cast<std::size_t>(o)]));
  }
  return t;
}

// A storage move of the selected node by δ (xy) lands at its current spot + δ: on the table
// (its footprint circle inside) and clear of every other node's current and target spot.
bool storage_ok(const sim::Problem& p, const CoreSample& s, const Spots& at,
                const Eigen::Vector2d& delta) {
  const auto& table = p.scene.table;
  const int sel = s.selected;
  const double r = p.scene.shapes[static_cast<std::size_t>(s.objects[sel])].radius;
  const Eigen::Vector2d lands = at.now[static_cast<std::size_t>(sel)] + delta;
  if (std::abs(lands.x()) > table.half_x() - r || std::abs(lands.y()) > table.half_y() - r)
    return false;
  for (Index j = 0; j < s.nodes.rows(); ++j) {
    if (j == sel) continue;
    const double clear = r + p.scene.shapes[static_cast<std::size_t>(s.objects[j])].radius;
    if (xy_distance(lands, at.now[static_cast<std::size_t>(j)]) < clear ||
        xy_distance(lands, at.target[static_cast<std::size_t>(j)]) < clear)
      return false;
  }
  return true;
}

// Rows of the selected nodes (G, 6) and their embeddings' row indices in the batch.
std::vector<std::int32_t> selected_rows(const CoreBatch& b) {
  std::vector<std::int32_t> rows(static_cast<std::size_t>(b.graphs.num_graphs()));
  for (std::int32_t g = 0; g < b.graphs.num_graphs(); ++g)
    rows[static_cast<std::size_t>(g)] = b.graphs.node_offset[g] + b.targets.selected[g];
  return rows;
}

double sigmoid(double v) {
  return 1.0 / (1.0 + std::exp(-v));
}

// One problem's samples through the four heads.
void add_problem(nn::NerpModel<float>& model, const sim::Problem& problem,
                 const std::vector<CoreSample>& samples, const NetReportOptions& o, NetReport& r) {
  std::vector<const CoreSample*> part;
  for (const CoreSample& s : samples) part.push_back(&s);
  const CoreBatch b = collate(part);
  const auto G = static_cast<Index>(part.size());
  const ag::Var<float> z =
      model.encode(b.graphs, ag::Var<float>(model_input(b, model.config())));  // (nodes, hidden)
  const std::vector<std::int32_t> rows = selected_rows(b);
  const ag::Var<float> z_sel = ag::gather_rows(z, rows);  // (G, hidden)
  Mat v_sel(G, 6);                                        // (G, 6)
  for (Index g = 0; g < G; ++g) v_sel.row(g) = b.x.row(rows[static_cast<std::size_t>(g)]);
  Rng rng = Rng(o.seed).split(static_cast<std::uint64_t>(problem.index));
  Rng spots = rng.split("uniform storage spots");  // its own stream: the others' draws stay

  // h_Φ: argmax node against the label and against the valid set.
  const Mat logits = model.selector_logits(z).value();  // (nodes, 1)
  for (Index g = 0; g < G; ++g) {
    const CoreSample& s = *part[static_cast<std::size_t>(g)];
    const std::int32_t off = b.graphs.node_offset[static_cast<std::size_t>(g)];
    Index best = 0;
    logits.middleRows(off, s.nodes.rows()).col(0).maxCoeff(&best);
    const std::vector<bool> valid = expert_valid_picks(problem, s.step, o.at_goal);
    r.top1_label += best == s.selected;
    r.top1_valid += valid[static_cast<std::size_t>(s.objects[best])];
    r.label_valid += valid[static_cast<std::size_t>(s.objects[s.selected])];
  }

  // π_Ω: dropout off, then B dropout proposals per sample.
  const Mat det = model.propose(z_sel, v_sel, false, rng).value();  // (G, 3)
  const Index B = o.proposals;
  std::vector<std::int32_t> rep(static_cast<std::size_t>(G * B));
  for (Index k = 0; k < G * B; ++k)
    rep[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(k / B);
  Mat v_rep(G * B, 6);
  for (Index k = 0; k < G * B; ++k) v_rep.row(k) = v_sel.row(k / B);
  const Mat sto = model.propose(ag::gather_rows(z_sel, rep), v_rep, true, rng).value();  // (G B, 3)
  for (Index g = 0; g < G; ++g) {
    const CoreSample& s = *part[static_cast<std::size_t>(g)];
    const Eigen::Vector2d label(s.delta.x(), s.delta.y());
    const double e = xy_distance({det(g, 0), det(g, 1)}, label);
    if (s.goal > 0.5f) {
      double best = INFINITY;
      for (Index k = g * B; k < (g + 1) * B; ++k)
        best = std::min(best, xy_distance({sto(k, 0), sto(k, 1)}, label));
      r.goal_error.push_back(e);
      r.goal_error_best.push_back(best);
      const Eigen::Vector2d offset(s.nodes(s.selected, 3) - s.nodes(s.selected, 0),
                                   s.nodes(s.selected, 4) - s.nodes(s.selected, 1));
      r.offset_error.push_back(xy_distance(offset, label));
    } else {
      r.storage_error.push_back(e);
      const Spots seen = observed_spots(s), world = true_spots(problem, s);
      r.storage_det_valid += storage_ok(problem, s, seen, {det(g, 0), det(g, 1)});
      bool any = false;
      for (Index k = g * B; k < (g + 1) * B; ++k) {
        const bool ok = storage_ok(problem, s, seen, {sto(k, 0), sto(k, 1)});
        r.storage_proposals += 1;
        r.storage_valid += ok;
        r.storage_world_valid += storage_ok(problem, s, world, {sto(k, 0), sto(k, 1)});
        any = any || ok;
      }
      r.storage_any_valid += any;
      r.storage_label_valid += storage_ok(problem, s, seen, label);
      r.storage_world_label_valid += storage_ok(problem, s, world, label);
      // Uniform spots: where the footprint is on the table, as a move from the observed spot.
      const double r_sel =
          problem.scene.shapes[static_cast<std::size_t>(s.objects[s.selected])].radius;
      const Eigen::Vector2d half(std::max(0.0, problem.scene.table.half_x() - r_sel),
                                 std::max(0.0, problem.scene.table.half_y() - r_sel));
      const Eigen::Vector2d from = seen.now[static_cast<std::size_t>(s.selected)];
      for (Index k = 0; k < B; ++k) {
        const Eigen::Vector2d at(spots.uniform(-half.x(), half.x()),
                                 spots.uniform(-half.y(), half.y()));
        r.storage_uniform_valid += storage_ok(problem, s, seen, at - from);
      }
    }
  }

  // r_Ψ: the expert's δ̄, and hard negatives δ̄ + ε around goal moves.
  std::vector<std::int32_t> goal_rows_of;
  std::vector<Vec3> goal_deltas;
  for (Index g = 0; g < G; ++g) {
    const CoreSample& s = *part[static_cast<std::size_t>(g)];
    goal_rows_of.push_back(static_cast<std::int32_t>(g));
    goal_deltas.push_back(s.delta);
    if (s.goal < 0.5f) continue;
    for (int h = 0; h < o.hard_per_sample; ++h) {
      const double len = rng.uniform(o.hard_min, o.hard_max), ang = rng.uniform(0, 2 * kPi);
      Vec3 d = s.delta;
      d.x() += static_cast<float>(len * std::cos(ang));
      d.y() += static_cast<float>(len * std::sin(ang));
      goal_rows_of.push_back(static_cast<std::int32_t>(g));
      goal_deltas.push_back(d);
    }
  }
  const auto M = static_cast<Index>(goal_deltas.size());
  Mat deltas(M, 3), v_goal(M, 6);  // (M, 3), (M, 6)
  for (Index k = 0; k < M; ++k) {
    deltas.row(k) = goal_deltas[static_cast<std::size_t>(k)].transpose();
    v_goal.row(k) = v_sel.row(goal_rows_of[static_cast<std::size_t>(k)]);
  }
  const Mat gl =
      model.goal_logits(ag::gather_rows(z_sel, goal_rows_of), v_goal, ag::Var<float>(deltas))
          .value();
  for (Index k = 0; k < M; ++k) {
    const Index g = goal_rows_of[static_cast<std::size_t>(k)];
    const bool expert_row = k == 0 || goal_rows_of[static_cast<std::size_t>(k - 1)] != g;
    const bool goal_move = part[static_cast<std::size_t>(g)]->goal > 0.5f;
    const double p = sigmoid(gl(k, 0));
    const double by_offset = -xy_distance(
        {deltas(k, 0), deltas(k, 1)}, {v_goal(k, 3) - v_goal(k, 0), v_goal(k, 4) - v_goal(k, 1)});
    if (!expert_row) {
      r.hard_scores.push_back(p);
      r.offset_hard_scores.push_back(by_offset);
    } else if (goal_move) {
      r.goal_scores.push_back(p);
      r.offset_goal_scores.push_back(by_offset);
    } else {
      r.storage_scores.push_back(p);
    }
  }
  r.samples += G;
}

double auc_of(const std::vector<double>& pos, const std::vector<double>& neg) {
  std::vector<double> s = pos;
  s.insert(s.end(), neg.begin(), neg.end());
  std::vector<int> l(pos.size(), 1);
  l.resize(s.size(), 0);
  return roc_auc(s, l);
}

// The share of errors within radius (0 for none).
double fraction_within(const std::vector<double>& errors, double radius) {
  if (errors.empty()) return 0;
  const auto n = std::count_if(errors.begin(), errors.end(), [&](double e) { return e <= radius; });
  return static_cast<double>(n) / static_cast<double>(errors.size());
}

}  // namespace

void NetReportOptions::validate() const {
  NERP_CHECK(proposals >= 1 && proposals <= 1024,
             "eval-nets: proposals " + std::to_string(proposals) + ": expected 1..1024");
  NERP_CHECK(best_radius > 0, "eval-nets: best_radius must be > 0");
  NERP_CHECK(hard_min > 0 && hard_max >= hard_min,
             "eval-nets: hard negatives need 0 < hard_min <= hard_max");
  NERP_CHECK(hard_per_sample >= 0, "eval-nets: hard_per_sample must be >= 0");
  NERP_CHECK(max_problems >= 0, "eval-nets: max_problems must be >= 0");
}

double NetReport::auc_hard() const {
  return auc_of(goal_scores, hard_scores);
}
double NetReport::auc_hard_offset() const {
  return auc_of(offset_goal_scores, offset_hard_scores);
}
double NetReport::auc_storage() const {
  return auc_of(goal_scores, storage_scores);
}
double NetReport::best_within(double radius) const {
  return fraction_within(goal_error_best, radius);
}
double NetReport::offset_within(double radius) const {
  return fraction_within(offset_error, radius);
}
double NetReport::storage_valid_fraction() const {
  return storage_proposals ? static_cast<double>(storage_valid) / storage_proposals : 0;
}
double NetReport::storage_det_valid_fraction() const {
  return storage_error.empty() ? 0 : static_cast<double>(storage_det_valid) / storage_error.size();
}
double NetReport::storage_uniform_valid_fraction() const {
  return storage_proposals ? static_cast<double>(storage_uniform_valid) / storage_proposals : 0;
}
double NetReport::storage_label_valid_fraction() const {
  return storage_error.empty() ? 0
                               : static_cast<double>(storage_label_valid) / storage_error.size();
}
double NetReport::storage_world_valid_fraction() const {
  return storage_proposals ? static_cast<double>(storage_world_valid) / storage_proposals : 0;
}
double NetReport::storage_world_label_valid_fraction() const {
  return storage_error.empty()
             ? 0
             : static_cast<double>(storage_world_label_valid) / storage_error.size();
}
double NetReport::storage_any_valid_fraction() const {
  return storage_error.empty() ? 0 : static_cast<double>(storage_any_valid) / storage_error.size();
}

NetReport report_nets(nn::NerpModel<float>& model, const std::string& dir,
                      const SampleOptions& sample_options, const NetReportOptions& options,
                      bool show_progress) {
  options.validate();
  sim::DatasetReader reader(dir);
  std::int64_t n = reader.size();
  if (options.max_problems > 0) n = std::min(n, options.max_problems);
  NERP_CHECK(n > 0, dir + ": the dataset holds no problems");
  const bool was_training = model.is_training();
  model.eval();
  const ag::NoGradGuard no_grad;
  NetReport r;
  if (!show_progress) ProgressBar::set_quiet(true);
  ProgressBar bar("eval-nets", n);
  for (std::int64_t i = 0; i < n; ++i) {
    const sim::Problem problem = reader.load(i);
    std::vector<CoreSample> samples;
    append_samples(problem, samples, r.stats, sample_options);
    r.problems += 1;
    if (!samples.empty()) add_problem(model, problem, samples, options, r);
    bar.tick();
  }
  bar.finish();
  if (was_training) model.train();
  r.goal_samples = static_cast<std::int64_t>(r.goal_error.size());
  r.storage_samples = static_cast<std::int64_t>(r.storage_error.size());
  NERP_CHECK(r.goal_samples > 0,
             dir + ": no goal-move sample could be made from " + std::to_string(n) + " problems");
  return r;
}

namespace {

std::string mm(double metres) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f mm", 1000 * metres);
  return b;
}
std::string pct(double f) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f%%", 100 * f);
  return b;
}
double frac(std::int64_t a, std::int64_t b) {
  return b ? static_cast<double>(a) / b : 0;
}

}  // namespace

std::string format_report(const NetReport& r, const NetReportOptions& o) {
  char b[4096];
  const double top1_valid = frac(r.top1_valid, r.samples);
  std::snprintf(
      b, sizeof b,
      "samples: %lld from %lld problems (%lld goal moves, %lld storage moves)\n"
      "delta-proposal, goal moves, dropout off: median %s, mean %s, p90 %s"
      "   (target: median <= 5 mm, mean <= 10 mm)\n"
      "delta-proposal, goal moves, best of %d dropout proposals within %s: %s   (target >= 95%%);"
      " median best %s\n"
      "perception floor, goal moves: the observed p_T - p_t misses the expert's move by median %s,"
      " mean %s; within %s on %s (the best of %d's reference)\n"
      "delta-proposal, storage moves: %s of %lld dropout proposals on the table and clear of the"
      " other objects' current and target spots   (target >= 90%%); dropout off %s of storage"
      " moves, at least one of the %d %s; references: a uniform spot on the table %s, the"
      " expert's own spot %s\n"
      "  the same proposals judged in the world (the objects' true spots, the true move): %s;"
      " the expert's own spot %s\n"
      "goal net: ROC AUC %.4f on hard negatives (%s <= |eps| <= %s)   (target >= 0.95);"
      " %.4f goal vs storage moves; ranking by the observed offset alone: %.4f\n"
      "selector: top-1 in the expert's valid moves %s   (target >= 95%%); top-1 = expert's pick"
      " %s; the expert's pick is valid in %s\n",
      static_cast<long long>(r.samples), static_cast<long long>(r.problems),
      static_cast<long long>(r.goal_samples), static_cast<long long>(r.storage_samples),
      mm(median(r.goal_error)).c_str(), mm(mean(r.goal_error)).c_str(),
      mm(quantile(r.goal_error, 0.9)).c_str(), o.proposals, mm(o.best_radius).c_str(),
      pct(r.best_within(o.best_radius)).c_str(), mm(median(r.goal_error_best)).c_str(),
      mm(median(r.offset_error)).c_str(), mm(mean(r.offset_error)).c_str(),
      mm(o.best_radius).c_str(), pct(r.offset_within(o.best_radius)).c_str(), o.proposals,
      pct(r.storage_valid_fraction()).c_str(), static_cast<long long>(r.storage_proposals),
      pct(r.storage_det_valid_fraction()).c_str(), o.proposals,
      pct(r.storage_any_valid_fraction()).c_str(), pct(r.storage_uniform_valid_fraction()).c_str(),
      pct(r.storage_label_valid_fraction()).c_str(), pct(r.storage_world_valid_fraction()).c_str(),
      pct(r.storage_world_label_valid_fraction()).c_str(), r.auc_hard(), mm(o.hard_min).c_str(),
      mm(o.hard_max).c_str(), r.auc_storage(), r.auc_hard_offset(), pct(top1_valid).c_str(),
      pct(frac(r.top1_label, r.samples)).c_str(), pct(frac(r.label_valid, r.samples)).c_str());
  return b;
}

std::string report_json(const NetReport& r, const NetReportOptions& o) {
  nlohmann::json j;
  j["options"] = {
      {"proposals", o.proposals}, {"best_radius", o.best_radius},         {"hard_min", o.hard_min},
      {"hard_max", o.hard_max},   {"hard_per_sample", o.hard_per_sample}, {"at_goal", o.at_goal},
      {"seed", o.seed},           {"max_problems", o.max_problems}};
  j["problems"] = r.problems;
  j["samples"] = r.samples;
  j["goal_samples"] = r.goal_samples;
  j["storage_samples"] = r.storage_samples;
  j["delta_goal"] = {{"median", median(r.goal_error)},
                     {"mean", mean(r.goal_error)},
                     {"p90", quantile(r.goal_error, 0.9)},
                     {"best_of_b_median", median(r.goal_error_best)},
                     {"best_of_b_within_radius", r.best_within(o.best_radius)}};
  j["offset_floor"] = {{"median", median(r.offset_error)},
                       {"mean", mean(r.offset_error)},
                       {"within_radius", r.offset_within(o.best_radius)}};
  j["delta_storage"] = {
      {"valid_fraction", r.storage_valid_fraction()},
      {"proposals", r.storage_proposals},
      {"dropout_off_valid_fraction", r.storage_det_valid_fraction()},
      {"any_of_b_valid_fraction", r.storage_any_valid_fraction()},
      {"uniform_spot_valid_fraction", r.storage_uniform_valid_fraction()},
      {"expert_label_valid_fraction", r.storage_label_valid_fraction()},
      {"world_valid_fraction", r.storage_world_valid_fraction()},
      {"world_expert_label_valid_fraction", r.storage_world_label_valid_fraction()}};
  if (!r.storage_error.empty()) j["delta_storage"]["median_error"] = median(r.storage_error);
  j["goal_net"] = {{"auc_hard", r.auc_hard()},
                   {"auc_storage", r.auc_storage()},
                   {"auc_hard_by_observed_offset", r.auc_hard_offset()}};
  j["selector"] = {{"top1_valid", frac(r.top1_valid, r.samples)},
                   {"top1_label", frac(r.top1_label, r.samples)},
                   {"label_valid", frac(r.label_valid, r.samples)}};
  return j.dump(2) + "\n";
}

namespace {

// Counts of `values` in `bins` bins over [lo, hi] (log10 spaced when `log_x`), clamped.
std::vector<double> histogram(const std::vector<double>& values, double lo, double hi, int bins,
                              bool log_x) {
  std::vector<double> h(static_cast<std::size_t>(bins), 0.0);
  for (double v : values) {
    double t =
        log_x ? (std::log10(std::max(v, lo)) - std::log10(lo)) / (std::log10(hi) - std::log10(lo))
              : (v - lo) / (hi - lo);
    const int k = std::clamp(static_cast<int>(t * bins), 0, bins - 1);
    h[static_cast<std::size_t>(k)] += 1.0 / static_cast<double>(values.size());
  }
  return h;
}

struct Hist {
  std::string label;
  std::vector<double> values;
  cv::Scalar colour;
};

void draw_panel(cv::Mat& img, const cv::Rect& box, const std::string& title,
                const std::vector<Hist>& series, double lo, double hi, bool log_x,
                const std::vector<std::pair<double, std::string>>& ticks) {
  const int bins = 40;
  const cv::Rect plot(box.x + 50, box.y + 30, box.width - 70, box.height - 80);
  cv::rectangle(img, plot, cv::Scalar(0, 0, 0), 1);
  cv::putText(img, title, {box.x + 50, box.y + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1,
              cv::LINE_AA);
  double top = 1e-9;
  std::vector<std::vector<double>> hs;
  for (const Hist& s : series) {
    hs.push_back(histogram(s.values, lo, hi, bins, log_x));
    top = std::max(top, *std::max_element(hs.back().begin(), hs.back().end()));
  }
  for (std::size_t k = 0; k < series.size(); ++k) {
    std::vector<cv::Point> pts;
    for (int i = 0; i < bins; ++i) {
      const int x0 = plot.x + plot.width * i / bins, x1 = plot.x + plot.width * (i + 1) / bins;
      const int y = plot.y + plot.height - static_cast<int>(plot.height * hs[k][i] / top);
      pts.push_back({x0, y});
      pts.push_back({x1, y});
    }
    cv::polylines(img, pts, false, series[k].colour, 2, cv::LINE_AA);
    cv::putText(img, series[k].label, {plot.x + plot.width - 260, plot.y + 18 + 18 * int(k)},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, series[k].colour, 1, cv::LINE_AA);
  }
  for (const auto& [v, text] : ticks) {
    const double t = log_x ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo))
                           : (v - lo) / (hi - lo);
    const int x = plot.x + static_cast<int>(t * plot.width);
    cv::line(img, {x, plot.y + plot.height}, {x, plot.y + plot.height + 5}, {0, 0, 0}, 1);
    cv::putText(img, text, {x - 14, plot.y + plot.height + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                {0, 0, 0}, 1, cv::LINE_AA);
  }
}

}  // namespace

void plot_report(const NetReport& r, const NetReportOptions& o, const std::string& png) {
  cv::Mat img(420, 1200, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar blue(180, 119, 31), orange(14, 127, 255), green(44, 160, 44);
  draw_panel(
      img, {0, 0, 600, 420}, "delta-proposal, goal moves: xy error (fraction of samples)",
      {{"dropout off", r.goal_error, blue},
       {"best of " + std::to_string(o.proposals) + " dropout", r.goal_error_best, orange}},
      1e-4, 1.0, true,
      {{1e-4, "0.1mm"}, {1e-3, "1mm"}, {5e-3, "5mm"}, {1e-2, "1cm"}, {1e-1, "10cm"}, {1.0, "1m"}});
  draw_panel(img, {600, 0, 600, 420}, "goal net r_psi: score (fraction of rows)",
             {{"goal moves (expert delta)", r.goal_scores, green},
              {"hard negatives (5mm-3cm off)", r.hard_scores, orange},
              {"storage moves", r.storage_scores, blue}},
             0.0, 1.0, false,
             {{0.0, "0"}, {0.25, "0.25"}, {0.5, "0.5"}, {0.75, "0.75"}, {1.0, "1"}});
  write_png(png, img.data, img.rows, img.cols, img.channels(), img.step);
}

}  // namespace nerp::train
