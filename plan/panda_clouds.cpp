#include "plan/panda_clouds.h"

#include <numeric>
#include <utility>

namespace nerp::plan::panda {

Sphere bounding_sphere(const Eigen::Matrix3Xd& p) {
  Sphere s;
  if (p.cols() == 0) return s;
  s.centre = (p.rowwise().minCoeff() + p.rowwise().maxCoeff()) / 2;
  s.radius = (p.colwise() - s.centre).colwise().norm().maxCoeff();
  return s;
}

Eigen::Matrix3Xd to_columns(const Mat& cloud) {
  return cloud.cast<double>().transpose();
}

Mat to_rows(const Eigen::Matrix3Xd& p) {
  return p.transpose().cast<float>();
}

Mat thinned(const Mat& cloud, int n, Rng& rng) {
  if (n <= 0 || cloud.rows() <= n) return cloud;
  std::vector<Index> idx(static_cast<std::size_t>(cloud.rows()));
  std::iota(idx.begin(), idx.end(), Index{0});
  rng.shuffle(idx);
  Mat out(n, 3);
  for (int i = 0; i < n; ++i) out.row(i) = cloud.row(idx[static_cast<std::size_t>(i)]);
  return out;
}

HeldCloud held_cloud(const Mat& cloud, const Mat& thin, const Eigen::Isometry3d& tcp) {
  HeldCloud h;
  const Eigen::Matrix3Xd all = tcp.inverse() * to_columns(cloud);
  h.points = tcp.inverse() * to_columns(thin);
  h.sphere = bounding_sphere(all);
  const Eigen::Vector3d lo = all.rowwise().minCoeff(), hi = all.rowwise().maxCoeff();
  for (int c = 0; c < 8; ++c)
    h.corners[c] =
        Eigen::Vector3d(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), c & 4 ? hi.z() : lo.z());
  return h;
}

std::vector<Mat> obstacle_clouds(const Perceived& per, int node) {
  std::vector<Mat> others;
  for (std::size_t j = 0; j < per.clouds.size(); ++j)
    if (static_cast<int>(j) != node && per.clouds[j].rows() > 0) others.push_back(per.clouds[j]);
  for (Mat& c : unmatched_clouds(per)) others.push_back(std::move(c));
  return others;
}

std::vector<Mat> unmatched_clouds(const Perceived& per) {
  std::vector<Mat> out;
  for (const int c : per.alignment.unmatched_current)
    if (c >= 0 && c < static_cast<int>(per.current_segments.size()) &&
        per.current_segments[static_cast<std::size_t>(c)].size() > 0)
      out.push_back(per.current_segments[static_cast<std::size_t>(c)].points);
  return out;
}

std::vector<OtherCloud> other_clouds(const std::vector<Mat>& clouds, int points, Rng& rng) {
  std::vector<OtherCloud> out;
  for (const Mat& o : clouds) {
    OtherCloud oc;
    oc.points = thinned(o, points, rng);
    oc.sphere = bounding_sphere(to_columns(o));
    out.push_back(std::move(oc));
  }
  return out;
}

}  // namespace nerp::plan::panda
