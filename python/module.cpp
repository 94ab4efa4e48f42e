// The `nerp` Python module (pybind11; docs/design.md §15): the frame planner, datasets and a
// simulated environment for closed-loop experiments, with numpy arrays in and dicts out.
//
//   p = nerp.Planner(model, collision, config)          # the networks, loaded once
//   s = p.start(target_rgb, target_depth, camera)        # a session towards a target frame
//   a = s.step(rgb, depth, last_ok=None)                 # dict: the fields of action.json
//   d = nerp.Dataset(folder); d.problem(i)               # scenes, views and clouds as arrays
//   env = nerp.Env(folder, problem); env.observe(); env.execute(a); env.success()
//
// Arrays: rgb (H, W, 3) uint8; depth (H, W) float (metres, 0 or NaN = no reading) or uint16
// (x camera["depth_scale"] metres); camera a dict of camera.json's keys (fx, fy, cx, cy, and
// optionally depth_scale, T_base_camera as a 4x4 array). Errors are nerp.Error (a ValueError)
// with nerp's message. The GIL is released while nerp computes.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/log.h"
#include "core/rng.h"
#include "plan/episode.h"
#include "plan/frame_session.h"
#include "plan/frames.h"
#include "plan/model_bundle.h"
#include "plan/observed_view.h"
#include "plan/panda_executor.h"
#include "plan/plan_log.h"
#include "plan/plan_settings.h"
#include "plan/teleport_executor.h"
#include "sim/dataset_reader.h"
#include "sim/frame_folder.h"
#include "sim/world.h"

namespace py = pybind11;
using nlohmann::json;

namespace nerp::python {
namespace {

// nlohmann::json -> Python objects (dict, list, float, int, str, bool, None).
py::object to_py(const json& j) {
  switch (j.type()) {
    case json::value_t::null:
      return py::none();
    case json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case json::value_t::number_float:
      return py::float_(j.get<double>());
    case json::value_t::string:
      return py::str(j.get<std::string>());
    case json::value_t::array: {
      py::list out;
      for (const json& v : j) out.append(to_py(v));
      return out;
    }
    default: {
      py::dict out;
      for (const auto& [k, v] : j.items()) out[py::str(k)] = to_py(v);
      return out;
    }
  }
}

// A camera dict (Python) -> camera.json's object, with the image size from the arrays.
json camera_json(const py::dict& camera, int width, int height) {
  json j;
  for (const auto& [k, v] : camera) {
    const std::string key = py::str(k);
    if (key == "T_base_camera") {
      const auto t = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
      NERP_CHECK(t && t.ndim() == 2 && t.shape(0) == 4 && t.shape(1) == 4,
                 "camera['T_base_camera']: expected a 4x4 array");
      json rows = json::array();
      for (int r = 0; r < 4; ++r) rows.push_back({t.at(r, 0), t.at(r, 1), t.at(r, 2), t.at(r, 3)});
      j[key] = rows;
    } else if (py::isinstance<py::int_>(v)) {
      j[key] = v.cast<std::int64_t>();
    } else {
      NERP_CHECK(py::isinstance<py::float_>(v), "camera['" + key + "']: expected a number");
      j[key] = v.cast<double>();
    }
  }
  if (!j.contains("width")) j["width"] = width;
  if (!j.contains("height")) j["height"] = height;
  if (!j.contains("depth_scale")) j["depth_scale"] = 0.001;  // only used for uint16 depth
  return j;
}

// Arrays and a camera dict -> a frame, with read_frame_folder's checks.
sim::CameraFrame frame_from(const py::array& rgb, const py::array& depth, const py::dict& camera,
                            const std::string& what) {
  NERP_CHECK(rgb.ndim() == 3 && rgb.shape(2) == 3,
             what + ": rgb: expected an (H, W, 3) uint8 array");
  NERP_CHECK(depth.ndim() == 2, what + ": depth: expected an (H, W) array");
  const auto h = static_cast<int>(rgb.shape(0)), w = static_cast<int>(rgb.shape(1));
  NERP_CHECK(depth.shape(0) == h && depth.shape(1) == w,
             what + ": depth is " + std::to_string(depth.shape(0)) + " x " +
                 std::to_string(depth.shape(1)) + ", rgb " + std::to_string(h) + " x " +
                 std::to_string(w));
  NERP_CHECK(py::dtype::of<std::uint8_t>().is(rgb.dtype()), what + ": rgb: expected uint8");
  sim::CameraFrame f = sim::camera_of(camera_json(camera, w, h), what + ": camera");
  NERP_CHECK(f.intrinsics.width == w && f.intrinsics.height == h,
             what + ": camera says " + std::to_string(f.intrinsics.width) + " x " +
                 std::to_string(f.intrinsics.height) + ", the arrays are " + std::to_string(w) +
                 " x " + std::to_string(h));
  const auto c = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(rgb);
  f.rgb.resize(static_cast<Index>(h) * w, 3);
  std::memcpy(f.rgb.data(), c.data(), static_cast<std::size_t>(h) * w * 3);
  if (py::dtype::of<std::uint16_t>().is(depth.dtype())) {
    const auto d =
        py::array_t<std::uint16_t, py::array::c_style | py::array::forcecast>::ensure(depth);
    sim::set_depth(f, d.data(), what + ": depth");
  } else {
    const auto d = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(depth);
    NERP_CHECK(d, what + ": depth: expected float (metres) or uint16 values");
    f.depth.resize(h, w);
    Index readings = 0;
    for (Index p = 0; p < static_cast<Index>(h) * w; ++p) {
      const float z = d.data()[p];
      f.depth.data()[p] = std::isfinite(z) && z > 0 ? z : 0.0f;
      readings += f.depth.data()[p] > 0;
    }
    NERP_CHECK(readings > 0, what + ": depth: no reading (every pixel is 0 or not finite)");
  }
  return f;
}

plan::LastExecution last_of(const py::object& last_ok) {
  if (last_ok.is_none()) return plan::LastExecution::kNone;
  return last_ok.cast<bool>() ? plan::LastExecution::kOk : plan::LastExecution::kFailed;
}

// The planner: FramePlanner behind a lock (one decision at a time per Planner object).
struct Planner {
  Planner(const std::string& model, const std::string& collision, const std::string& config,
          const std::vector<std::string>& overrides)
      : settings(plan::PlanSettings::load(config, overrides)),
        planner(std::make_shared<plan::FramePlanner>(model, collision, settings)) {}
  plan::PlanSettings settings;
  std::shared_ptr<plan::FramePlanner> planner;
  std::shared_ptr<std::mutex> mutex = std::make_shared<std::mutex>();
};

struct Session {
  std::shared_ptr<plan::FramePlanner> planner;
  std::shared_ptr<std::mutex> mutex;
  plan::FrameTarget target;
  plan::SessionState state;
  py::dict camera;  // the target's, for steps that give none
  // The last decision with what it saw (table frame): what a robot executor (Env's Panda)
  // grasps from.
  std::shared_ptr<plan::FrameAction> last;

  py::object step(const py::array& rgb, const py::array& depth, const py::object& last_ok,
                  const py::object& camera_or_none) {
    const py::dict cam = camera_or_none.is_none() ? camera : camera_or_none.cast<py::dict>();
    const sim::CameraFrame frame = frame_from(rgb, depth, cam, "current frame");
    const plan::LastExecution last = last_of(last_ok);
    json j;
    {
      const py::gil_scoped_release release;
      const std::lock_guard<std::mutex> lock(*mutex);
      plan::SessionState next = state;  // unchanged when the step throws
      auto a = std::make_shared<plan::FrameAction>(
          planner->decide(target, frame, "current frame", next, last));
      state = next;
      j = plan::action_to_json(*a, target, planner->model_hashes());
      this->last = std::move(a);
    }
    return to_py(j);
  }
};

Session start(const Planner& p, const py::array& rgb, const py::array& depth,
              const py::dict& camera) {
  Session s;
  s.planner = p.planner;
  s.mutex = p.mutex;
  s.camera = camera;
  const sim::CameraFrame frame = frame_from(rgb, depth, camera, "target frame");
  {
    const py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(*p.mutex);
    s.target = p.planner->perceive_target(frame, "target frame");
  }
  s.state.seed = p.settings.seed;
  s.state.table = s.target.table;
  return s;
}

py::array_t<double> matrix4(const Eigen::Isometry3d& t) {
  py::array_t<double> out({4, 4});
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out.mutable_at(r, c) = t.matrix()(r, c);
  return out;
}

template <class M>
py::array as_array(const M& m) {  // (rows, cols) row-major copy
  using T = typename M::Scalar;
  py::array_t<T> out({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  for (Index r = 0; r < m.rows(); ++r)
    for (Index c = 0; c < m.cols(); ++c) out.mutable_at(r, c) = m(r, c);
  return out;
}

struct Dataset {
  explicit Dataset(const std::string& dir)
      : dir(dir), reader(std::make_shared<sim::DatasetReader>(dir)) {}
  std::string dir;
  std::shared_ptr<sim::DatasetReader> reader;

  std::int64_t size() const { return reader->size(); }
  sim::Problem load(std::int64_t i) const {
    NERP_CHECK(i >= 0 && i < reader->size(), dir + ": problem " + std::to_string(i) +
                                                 " out of range (0.." +
                                                 std::to_string(reader->size() - 1) + ")");
    return reader->load(i);
  }
  py::dict problem(std::int64_t i) const {
    const sim::Problem p = load(i);
    py::dict out = to_py(plan::scene_to_json(p.scene)).cast<py::dict>();
    out["index"] = p.index;
    out["expert_solved"] = p.success;
    py::list views;
    for (const sim::Observation& o : p.observations) {
      py::dict v;
      v["kind"] = o.kind == sim::Observation::Kind::kInitial  ? "initial"
                  : o.kind == sim::Observation::Kind::kTarget ? "target"
                                                              : "after_step";
      v["step"] = o.step;
      v["camera_pose"] = matrix4(o.camera_pose);  // camera -> table frame
      v["instance_ids"] = o.instance_ids;
      const Index per = o.num_objects() > 0 ? o.xyz.rows() / o.num_objects() : 0;
      py::list clouds, colours;
      for (int k = 0; k < o.num_objects(); ++k) {
        clouds.append(as_array(o.xyz.middleRows(k * per, per).eval()));
        colours.append(as_array(o.rgb.middleRows(k * per, per).eval()));
      }
      v["clouds"] = clouds;    // (K) (P, 3) float32, table frame
      v["colours"] = colours;  // (K) (P, 3) uint8
      views.append(v);
    }
    out["views"] = views;
    return out;
  }
};

// A simulated robot cell for closed loops from Python: the problem's world, its camera (the
// dataset's, as rendered; the pose of its first view), the teleport executor or the simulated
// Panda (grasp from the observed cloud, MPPI with u_xi, place: plan/panda_executor.h).
struct Env {
  Env(const Dataset& data, std::int64_t problem, const std::string& executor,
      const std::string& config, const std::vector<std::string>& overrides,
      const std::string& collision)
      : settings(plan::PlanSettings::load(config, overrides)), executor(executor) {
    NERP_CHECK(executor == "teleport" || executor == "panda",
               "executor '" + executor + "': expected teleport or panda");
    if (executor == "panda") {
      NERP_CHECK(!collision.empty(),
                 "executor 'panda': give collision= (the collision-net folder; the Panda checks "
                 "the held object with u_xi)");
      coll = std::make_unique<plan::LoadedCollisionNet>(plan::load_collision_net(collision));
      pair = std::make_unique<plan::CollisionNetPairModel>(*coll->net, coll->num_points);
      panda = std::make_unique<plan::PandaExecutor>(settings.panda, pair.get());
    }
    exec_rng = Rng(settings.seed).split(static_cast<std::uint64_t>(problem)).split("execute");
    const sim::Problem p = data.load(problem);
    scene = p.scene;
    NERP_CHECK(!p.observations.empty(),
               data.dir + ": problem " + std::to_string(problem) + " has no camera pose");
    camera_pose = p.observations[0].camera_pose;
    camera = data.reader->manifest().camera;
    world = std::make_unique<sim::World>(sim::build_world(scene, scene.initial));
    teleport = plan::TeleportExecutor(settings.teleport);
    noise_rng = Rng(settings.seed).split(static_cast<std::uint64_t>(problem)).split("noise");
  }

  py::dict view_of(const sim::World& w) {
    sim::RgbdFrame f;
    {
      const py::gil_scoped_release release;
      const sim::RayCastCamera cam(camera, camera_pose);
      sim::RenderParams r = settings.episode.view.render;
      f = cam.render(w, r, r.noise.enabled() ? &noise_rng : nullptr);
    }
    py::array_t<std::uint8_t> rgb({f.height, f.width, 3});
    std::memcpy(rgb.mutable_data(), f.rgb.data(), static_cast<std::size_t>(f.rgb.size()));
    py::array_t<float> depth({f.height, f.width});
    std::memcpy(depth.mutable_data(), f.depth.data(), sizeof(float) * f.depth.size());
    py::dict cam;
    cam["width"] = camera.width;
    cam["height"] = camera.height;
    cam["fx"] = camera.fx;
    cam["fy"] = camera.fy;
    cam["cx"] = camera.cx;
    cam["cy"] = camera.cy;
    cam["T_base_camera"] = matrix4(camera_pose);  // the base frame is the table frame
    py::dict out;
    out["rgb"] = rgb;
    out["depth"] = depth;
    out["camera"] = cam;
    return out;
  }
  py::dict observe() { return view_of(*world); }
  py::dict target() { return view_of(sim::build_world(scene, scene.target)); }

  // The object nearest (in x, y) to the action's object position (the one a grasp of the
  // segment takes), moved by the action's base-frame δ: teleported, or carried by the Panda,
  // which grasps from the session's last perception (so `session` is required with it).
  bool execute(const py::dict& action, const py::object& session) {
    const json a =
        json::parse(py::module_::import("json").attr("dumps")(action).cast<std::string>());
    NERP_CHECK(a.value("status", "") == "move",
               "execute: the action is not a move (status '" + a.value("status", "?") + "')");
    NERP_CHECK(a.contains("object") && a["object"].contains("position") &&
                   a["object"]["position"].contains("base") && a.contains("delta") &&
                   a["delta"].contains("base"),
               "execute: the action has no base-frame position and delta (the frames lacked "
               "T_base_camera)");
    const json& pos = a["object"]["position"]["base"];
    const Eigen::Vector2d at(pos[0].get<double>(), pos[1].get<double>());
    int best = 1;
    for (int k = 1; k <= scene.size(); ++k)
      if ((world->pose(k).translation().head<2>() - at).norm() <
          (world->pose(best).translation().head<2>() - at).norm())
        best = k;
    plan::ExecutionRequest req;
    req.world_id = best;
    req.delta = Vec3(a["delta"]["base"][0].get<float>(), a["delta"]["base"][1].get<float>(),
                     a["delta"]["base"][2].get<float>());
    if (!panda) {
      const py::gil_scoped_release release;
      return teleport.execute(*world, req).ok;
    }
    NERP_CHECK(!session.is_none(),
               "execute: executor 'panda' needs session= (the Session whose "
               "step gave the action: the grasp uses its perception)");
    const Session& s = session.cast<const Session&>();
    NERP_CHECK(
        s.last && s.last->decision_index == a.value("decision", -1) && s.last->base_from_table,
        "execute: the action is not the session's last decision");
    // The simulator's base frame is its world frame: the Panda works there.
    const plan::Perceived per = plan::transformed(s.last->perceived, *s.last->base_from_table);
    const plan::Decision d = plan::transformed(s.last->decision, *s.last->base_from_table);
    req.delta = d.delta;
    req.decision = &d;
    req.perceived = &per;
    req.node = d.node;
    Rng r = exec_rng.split(static_cast<std::uint64_t>(executed++));
    req.rng = &r;
    const py::gil_scoped_release release;
    last_failure = panda->execute(*world, req);
    return last_failure.ok;
  }

  // Every object's true reference position against its target, as the evaluation judges it.
  py::dict success() const {
    const std::vector<double> e = plan::object_errors(scene, *world);
    double worst = 0, sum = 0;
    for (const double x : e) worst = std::max(worst, x), sum += x;
    py::dict out;
    py::dict within;
    for (const double r : settings.episode.thresholds) within[py::float_(r)] = worst <= r;
    out["within"] = within;
    out["max_error"] = worst;
    out["mean_error"] = e.empty() ? 0.0 : sum / static_cast<double>(e.size());
    return out;
  }

  plan::PlanSettings settings;
  sim::SceneSpec scene;
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();
  sim::CameraIntrinsics camera;
  std::unique_ptr<sim::World> world;
  plan::TeleportExecutor teleport;
  Rng noise_rng;
  std::string executor;
  std::unique_ptr<plan::LoadedCollisionNet> coll;
  std::unique_ptr<plan::CollisionNetPairModel> pair;
  std::unique_ptr<plan::PandaExecutor> panda;
  Rng exec_rng;
  int executed = 0;
  plan::ExecutionResult last_failure;
};

}  // namespace
}  // namespace nerp::python

PYBIND11_MODULE(_nerp, m) {
  using namespace nerp::python;
  m.doc() = "nerp: neural rearrangement planning from RGB-D frames (docs/design.md §15)";
  m.attr("__version__") = nerp::version_string();
  py::register_exception<nerp::Error>(m, "Error", PyExc_ValueError);

  py::class_<Planner>(m, "Planner", "The NeRP planner over loaded networks.")
      .def(py::init<const std::string&, const std::string&, const std::string&,
                    const std::vector<std::string>&>(),
           py::arg("model"), py::arg("collision") = "", py::arg("config") = "",
           py::arg("overrides") = std::vector<std::string>{},
           "model, collision: run or model folders; config: a plan config (configs/plan/"
           "nerp.yaml; '' = built-in defaults); overrides: ['planner.n_rollouts=8', ...]")
      .def("start", &start, py::arg("rgb"), py::arg("depth"), py::arg("camera"),
           "A session towards the target frame: the table is estimated in it, its objects "
           "segmented.");
  py::class_<Session>(m, "Session", "One rearrangement: the target, the horizon, the memory.")
      .def("step", &Session::step, py::arg("rgb"), py::arg("depth"),
           py::arg("last_ok") = py::none(), py::arg("camera") = py::none(),
           "One decision from the current frame. last_ok: how the last action went (None "
           "before the first, or after a stop). Returns the fields of action.json.")
      .def_property_readonly("state", [](const Session& s) { return to_py(s.state.to_json()); });
  py::class_<Dataset>(m, "Dataset", "A dataset folder written by nerp datagen.")
      .def(py::init<const std::string&>(), py::arg("folder"))
      .def("__len__", &Dataset::size)
      .def("problem", &Dataset::problem, py::arg("index"),
           "Problem index (0-based): table, objects (family, params, colour, initial and "
           "target poses) and views (camera pose, per-object clouds as arrays).");
  py::class_<Env>(m, "Env", "A simulated cell: render, execute, judge (teleport executor).")
      .def(py::init([](const py::object& data, std::int64_t problem, const std::string& executor,
                       const std::string& config, const std::vector<std::string>& overrides,
                       const std::string& collision) {
             const Dataset d = py::isinstance<Dataset>(data) ? data.cast<Dataset>()
                                                             : Dataset(data.cast<std::string>());
             return std::make_unique<Env>(d, problem, executor, config, overrides, collision);
           }),
           py::arg("dataset"), py::arg("problem"), py::arg("executor") = "teleport",
           py::arg("config") = "", py::arg("overrides") = std::vector<std::string>{},
           py::arg("collision") = "",
           "executor: teleport, or panda (the simulated arm; needs collision=, the collision-net "
           "folder, and execute(action, session=))")
      .def("observe", &Env::observe, "The current view: dict(rgb, depth (metres), camera).")
      .def("target", &Env::target, "The target view, as observe().")
      .def("execute", &Env::execute, py::arg("action"), py::arg("session") = py::none(),
           "Carries out a move (its base-frame position and delta); True when it went through. "
           "With the Panda, session= is the Session whose step gave the action.")
      .def_property_readonly(
          "last_failure",
          [](const Env& e) { return e.last_failure.ok ? std::string() : e.last_failure.failure; },
          "Why the Panda's last execution failed ('' when it went through)")
      .def("success", &Env::success, "Per success radius whether every object is within it.");
}
