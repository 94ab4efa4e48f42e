// Shard file layout (HDF5, all datasets contiguous, little-endian). M problems, O objects,
// S expert steps, V observations, C object clouds in the shard; P points per object.
// Ragged per-problem data is packed and indexed by offset arrays (h5py-friendly, and one
// problem is a few hyperslab reads):
//
//   attributes   format, nerp_version, seed, shard, first_problem, end_problem,
//                points_per_object, family_names ("box,cylinder,..." = family codes 0,1,...)
//   camera_intrinsics   (6) f64        width, height, fx, fy, cx, cy as rendered
//   problem_index       (M) i64        generator index (Rng(seed).split(index))
//   success             (M) u8         the expert reached every goal
//   table               (M, 3) f64     size_x, size_y, thickness (metres)
//   object_offset       (M + 1) i64    problem m's objects are [off[m], off[m + 1])
//   object_family       (O) i32        family code
//   object_color        (O, 3) f32     linear RGB in [0, 1]
//   object_param_offset (O + 1) i64    into object_params (param_names(family) order)
//   object_params       (Q) f64
//   initial_pose, target_pose (O, 3) f64   x, y, yaw (metres, radians; table frame)
//   step_offset         (M + 1) i64    problem m's expert steps
//   step_object         (S) i32        object index within the problem
//   step_translation    (S, 3) f64     dx, dy, dz
//   step_yaw_change     (S) f64
//   step_to_goal        (S) u8         1 goal move, 0 storage move
//   step_from, step_to  (S, 3) f64     planar poses before and after
//   observation_offset  (M + 1) i64    problem m's views: initial, target, after each step
//   observation_kind    (V) u8         0 initial, 1 target, 2 after a step
//   observation_step    (V) i32        the step just executed, or -1
//   camera_pose         (V, 4, 4) f64  camera -> table frame (OpenCV camera axes)
//   cloud_offset        (V + 1) i64    view v's object clouds
//   cloud_instance_id   (C) i32        object index + 1
//   cloud_visible_points (C) i32       points seen before resampling to P
//   cloud_xyz           (C, P, 3) f32  table frame, metres
//   cloud_rgb           (C, P, 3) u8
#include "sim/dataset_shard.h"

#include <algorithm>
#include <sstream>

#include "core/error.h"
#include "sim/dataset_h5.h"

namespace nerp::sim {
namespace {

using I64 = std::int64_t;
using I32 = std::int32_t;
using U8 = std::uint8_t;

std::string family_names() {
  std::string s;
  for (ShapeFamily f : kAllFamilies) s += (s.empty() ? "" : ",") + std::string(family_name(f));
  return s;
}

void push_pose(std::vector<double>& v, const PlanarPose& p) {
  v.insert(v.end(), {p.x, p.y, p.yaw});
}
PlanarPose pose_at(const std::vector<double>& v, std::size_t row) {
  return {v[3 * row], v[3 * row + 1], v[3 * row + 2]};
}

}  // namespace

void write_shard(const std::string& path, const ShardHeader& h,
                 const std::vector<Problem>& problems) {
  const int p = h.points_per_object;
  NERP_CHECK(p >= 1, "write_shard: points_per_object: expected >= 1");
  std::vector<I64> index, obj_off{0}, param_off{0}, step_off{0}, obs_off{0}, cloud_off{0};
  std::vector<U8> success, to_goal, kind;
  std::vector<double> table, params, initial, target, trans, yaw, from, to, cam;
  std::vector<I32> family, step_obj, obs_step, inst, visible;
  std::vector<float> color, xyz;
  std::vector<U8> rgb;
  for (const Problem& pr : problems) {
    NERP_CHECK(pr.index >= h.first_problem && pr.index < h.end_problem,
               path + ": problem " + std::to_string(pr.index) + " is outside the shard's range");
    index.push_back(pr.index);
    success.push_back(pr.success ? 1 : 0);
    table.insert(table.end(),
                 {pr.scene.table.size_x, pr.scene.table.size_y, pr.scene.table.thickness});
    for (int k = 0; k < pr.scene.size(); ++k) {
      const Shape& s = pr.scene.shapes[static_cast<std::size_t>(k)];
      family.push_back(static_cast<I32>(s.family));
      color.insert(color.end(), {s.color.x(), s.color.y(), s.color.z()});
      params.insert(params.end(), s.params.begin(), s.params.end());
      param_off.push_back(static_cast<I64>(params.size()));
      push_pose(initial, pr.scene.initial[static_cast<std::size_t>(k)]);
      push_pose(target, pr.scene.target[static_cast<std::size_t>(k)]);
    }
    obj_off.push_back(static_cast<I64>(family.size()));
    for (const ExpertStep& s : pr.steps) {
      step_obj.push_back(s.object);
      trans.insert(trans.end(), {s.translation.x(), s.translation.y(), s.translation.z()});
      yaw.push_back(s.yaw_change);
      to_goal.push_back(s.to_goal ? 1 : 0);
      push_pose(from, s.from);
      push_pose(to, s.to);
    }
    step_off.push_back(static_cast<I64>(step_obj.size()));
    for (const Observation& o : pr.observations) {
      NERP_CHECK(o.xyz.rows() == static_cast<Eigen::Index>(o.num_objects()) * p &&
                     o.rgb.rows() == o.xyz.rows() &&
                     o.visible_points.size() == o.instance_ids.size(),
                 path + ": problem " + std::to_string(pr.index) +
                     ": observation clouds do not hold points_per_object points per object");
      kind.push_back(static_cast<U8>(o.kind));
      obs_step.push_back(o.step);
      // Row-major 4x4 matrix.
      const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m = o.camera_pose.matrix();
      cam.insert(cam.end(), m.data(), m.data() + 16);
      inst.insert(inst.end(), o.instance_ids.begin(), o.instance_ids.end());
      visible.insert(visible.end(), o.visible_points.begin(), o.visible_points.end());
      xyz.insert(xyz.end(), o.xyz.data(), o.xyz.data() + o.xyz.size());
      rgb.insert(rgb.end(), o.rgb.data(), o.rgb.data() + o.rgb.size());
      cloud_off.push_back(static_cast<I64>(inst.size()));
    }
    obs_off.push_back(static_cast<I64>(kind.size()));
  }

  h5::File f = h5::File::create(path);
  f.set_attr("format", h.format);
  f.set_attr("nerp_version", h.nerp_version);
  f.set_attr("seed", static_cast<I64>(h.seed));
  f.set_attr("shard", h.shard);
  f.set_attr("first_problem", h.first_problem);
  f.set_attr("end_problem", h.end_problem);
  f.set_attr("points_per_object", static_cast<I64>(p));
  f.set_attr("family_names", family_names());
  const CameraIntrinsics& c = h.camera;
  f.write("camera_intrinsics",
          std::vector<double>{static_cast<double>(c.width), static_cast<double>(c.height), c.fx,
                              c.fy, c.cx, c.cy});
  using D = std::vector<hsize_t>;
  const auto m = static_cast<hsize_t>(index.size()), o = static_cast<hsize_t>(family.size()),
             s = static_cast<hsize_t>(step_obj.size()), v = static_cast<hsize_t>(kind.size()),
             cl = static_cast<hsize_t>(inst.size()), pp = static_cast<hsize_t>(p);
  f.write("problem_index", index);
  f.write("success", success);
  f.write("table", table.data(), D{m, 3});
  f.write("object_offset", obj_off);
  f.write("object_family", family);
  f.write("object_color", color.data(), D{o, 3});
  f.write("object_param_offset", param_off);
  f.write("object_params", params);
  f.write("initial_pose", initial.data(), D{o, 3});
  f.write("target_pose", target.data(), D{o, 3});
  f.write("step_offset", step_off);
  f.write("step_object", step_obj);
  f.write("step_translation", trans.data(), D{s, 3});
  f.write("step_yaw_change", yaw);
  f.write("step_to_goal", to_goal);
  f.write("step_from", from.data(), D{s, 3});
  f.write("step_to", to.data(), D{s, 3});
  f.write("observation_offset", obs_off);
  f.write("observation_kind", kind);
  f.write("observation_step", obs_step);
  f.write("camera_pose", cam.data(), D{v, 4, 4});
  f.write("cloud_offset", cloud_off);
  f.write("cloud_instance_id", inst);
  f.write("cloud_visible_points", visible);
  f.write("cloud_xyz", xyz.data(), D{cl, pp, 3});
  f.write("cloud_rgb", rgb.data(), D{cl, pp, 3});
  f.close();
}

struct ShardReader::Impl {
  h5::File file;
  ShardHeader header;
  std::vector<ProblemSummary> summaries;
  std::vector<I64> obj_off, param_off, step_off, obs_off, cloud_off;
  std::vector<ShapeFamily> families;  // file family code -> family
};

ShardReader::ShardReader(const std::string& path)
    : impl_(new Impl{h5::File::open(path), {}, {}, {}, {}, {}, {}, {}, {}}) {
  Impl& d = *impl_;
  h5::File& f = d.file;
  ShardHeader& h = d.header;
  h.format = f.attr_string("format");
  if (h.format != kDatasetFormat)
    throw Error(path + ": format: expected '" + std::string(kDatasetFormat) + "', found '" +
                h.format + "'");
  h.nerp_version = f.attr_string("nerp_version");
  h.seed = static_cast<std::uint64_t>(f.attr_int("seed"));
  h.shard = f.attr_int("shard");
  h.first_problem = f.attr_int("first_problem");
  h.end_problem = f.attr_int("end_problem");
  h.points_per_object = static_cast<int>(f.attr_int("points_per_object"));
  const std::vector<double> k = f.read_all<double>("camera_intrinsics");
  NERP_CHECK(k.size() == 6, path + ": camera_intrinsics: expected 6 values");
  h.camera.width = static_cast<int>(k[0]);
  h.camera.height = static_cast<int>(k[1]);
  h.camera.fx = k[2];
  h.camera.fy = k[3];
  h.camera.cx = k[4];
  h.camera.cy = k[5];
  std::stringstream names(f.attr_string("family_names"));
  for (std::string n; std::getline(names, n, ',');) d.families.push_back(family_from_name(n));

  const std::vector<I64> index = f.read_all<I64>("problem_index");
  const std::vector<U8> success = f.read_all<U8>("success");
  d.obj_off = f.read_all<I64>("object_offset");
  d.param_off = f.read_all<I64>("object_param_offset");
  d.step_off = f.read_all<I64>("step_offset");
  d.obs_off = f.read_all<I64>("observation_offset");
  d.cloud_off = f.read_all<I64>("cloud_offset");
  const std::size_t m = index.size();
  NERP_CHECK(success.size() == m && d.obj_off.size() == m + 1 && d.step_off.size() == m + 1 &&
                 d.obs_off.size() == m + 1 &&
                 d.param_off.size() == static_cast<std::size_t>(d.obj_off.back()) + 1 &&
                 d.cloud_off.size() == static_cast<std::size_t>(d.obs_off.back()) + 1,
             path + ": inconsistent index arrays (damaged shard?)");
  for (std::size_t j = 0; j < m; ++j)
    d.summaries.push_back({index[j], success[j] != 0,
                           static_cast<int>(d.obj_off[j + 1] - d.obj_off[j]),
                           static_cast<int>(d.step_off[j + 1] - d.step_off[j])});
}

ShardReader::~ShardReader() = default;
ShardReader::ShardReader(ShardReader&&) noexcept = default;
ShardReader& ShardReader::operator=(ShardReader&&) noexcept = default;

const ShardHeader& ShardReader::header() const {
  return impl_->header;
}
int ShardReader::size() const {
  return static_cast<int>(impl_->summaries.size());
}
const ProblemSummary& ShardReader::summary(int j) const {
  NERP_CHECK(j >= 0 && j < size(), impl_->file.path() + ": problem " + std::to_string(j) +
                                       " of the shard out of range [0, " + std::to_string(size()) +
                                       ")");
  return impl_->summaries[static_cast<std::size_t>(j)];
}

Problem ShardReader::load(int j) const {
  const ProblemSummary& sum = summary(j);
  const Impl& d = *impl_;
  const h5::File& f = d.file;
  const auto ju = static_cast<std::size_t>(j);
  const int p = d.header.points_per_object;
  Problem pr;
  pr.index = sum.index;
  pr.success = sum.success;

  const std::vector<double> table = f.read_rows<double>("table", ju, 1);
  pr.scene.table = TableSpec{table[0], table[1], table[2]};
  const auto o0 = static_cast<hsize_t>(d.obj_off[ju]), on = static_cast<hsize_t>(sum.num_objects);
  const std::vector<I32> family = f.read_rows<I32>("object_family", o0, on);
  const std::vector<float> color = f.read_rows<float>("object_color", o0, on);
  const std::vector<double> initial = f.read_rows<double>("initial_pose", o0, on);
  const std::vector<double> target = f.read_rows<double>("target_pose", o0, on);
  const auto q0 = static_cast<hsize_t>(d.param_off[o0]);
  const std::vector<double> params =
      f.read_rows<double>("object_params", q0, static_cast<hsize_t>(d.param_off[o0 + on]) - q0);
  for (std::size_t k = 0; k < on; ++k) {
    NERP_CHECK(family[k] >= 0 && static_cast<std::size_t>(family[k]) < d.families.size(),
               f.path() + ": problem " + std::to_string(sum.index) + ": bad family code");
    const auto b = static_cast<std::size_t>(d.param_off[o0 + k]) - q0,
               e = static_cast<std::size_t>(d.param_off[o0 + k + 1]) - q0;
    pr.scene.shapes.push_back(
        make_shape(d.families[static_cast<std::size_t>(family[k])],
                   std::vector<double>(params.begin() + b, params.begin() + e),
                   Eigen::Vector3f(color[3 * k], color[3 * k + 1], color[3 * k + 2])));
    pr.scene.initial.push_back(pose_at(initial, k));
    pr.scene.target.push_back(pose_at(target, k));
  }

  const auto s0 = static_cast<hsize_t>(d.step_off[ju]), sn = static_cast<hsize_t>(sum.num_steps);
  const std::vector<I32> step_obj = f.read_rows<I32>("step_object", s0, sn);
  const std::vector<double> trans = f.read_rows<double>("step_translation", s0, sn);
  const std::vector<double> yaw = f.read_rows<double>("step_yaw_change", s0, sn);
  const std::vector<U8> to_goal = f.read_rows<U8>("step_to_goal", s0, sn);
  const std::vector<double> from = f.read_rows<double>("step_from", s0, sn);
  const std::vector<double> to = f.read_rows<double>("step_to", s0, sn);
  for (std::size_t s = 0; s < sn; ++s) {
    ExpertStep st;
    st.object = step_obj[s];
    st.translation = Eigen::Vector3d(trans[3 * s], trans[3 * s + 1], trans[3 * s + 2]);
    st.yaw_change = yaw[s];
    st.to_goal = to_goal[s] != 0;
    st.from = pose_at(from, s);
    st.to = pose_at(to, s);
    pr.steps.push_back(st);
  }

  const auto v0 = static_cast<hsize_t>(d.obs_off[ju]),
             vn = static_cast<hsize_t>(d.obs_off[ju + 1]) - v0;
  const std::vector<U8> kind = f.read_rows<U8>("observation_kind", v0, vn);
  const std::vector<I32> obs_step = f.read_rows<I32>("observation_step", v0, vn);
  const std::vector<double> cam = f.read_rows<double>("camera_pose", v0, vn);
  const auto c0 = static_cast<hsize_t>(d.cloud_off[v0]),
             cn = static_cast<hsize_t>(d.cloud_off[v0 + vn]) - c0;
  const std::vector<I32> inst = f.read_rows<I32>("cloud_instance_id", c0, cn);
  const std::vector<I32> visible = f.read_rows<I32>("cloud_visible_points", c0, cn);
  const std::vector<float> xyz = f.read_rows<float>("cloud_xyz", c0, cn);
  const std::vector<U8> rgb = f.read_rows<U8>("cloud_rgb", c0, cn);
  for (std::size_t v = 0; v < vn; ++v) {
    Observation o;
    o.kind = static_cast<Observation::Kind>(kind[v]);
    o.step = obs_step[v];
    o.camera_pose.matrix() =
        Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(cam.data() + 16 * v);
    const auto b = static_cast<std::size_t>(d.cloud_off[v0 + v]) - c0,
               e = static_cast<std::size_t>(d.cloud_off[v0 + v + 1]) - c0;
    o.instance_ids.assign(inst.begin() + b, inst.begin() + e);
    o.visible_points.assign(visible.begin() + b, visible.begin() + e);
    const auto rows = static_cast<Eigen::Index>((e - b) * p);
    o.xyz = Eigen::Map<const MatT<float>>(xyz.data() + b * p * 3, rows, 3);
    o.rgb = Eigen::Map<const Eigen::Matrix<U8, Eigen::Dynamic, 3, Eigen::RowMajor>>(
        rgb.data() + b * p * 3, rows, 3);
    pr.observations.push_back(std::move(o));
  }
  return pr;
}

}  // namespace nerp::sim
