// nerp bench serve: the time of a `nerp serve` step as a robot's client sees it (multipart PNG
// upload, decoding, perception, the decision, the JSON answer), with 1 and more sessions
// stepping at once, against the in-process decision on the same frames and this machine's GEMM
// peak. The server is nerp serve's own routes, run in this process on a free localhost port.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

#include <unistd.h>

#include "core/atomic_file.h"
#include "core/gemm_bench.h"
#include "core/log.h"
#include "core/rng.h"
#include "core/stats.h"
#include "plan/plan_settings.h"
#include "plan/planning_service.h"
#include "serve_routes.h"
#include "sim/dataset_reader.h"
#include "sim/frame_folder.h"
#include "subcommands.h"

namespace nerp::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Args {
  std::string model, collision, config, data;
  int problems = 4, steps = 5;
  std::vector<int> sessions{1, 2};
  std::vector<std::string> overrides;
};

// One problem's frames as uploads: the target and the initial view, rendered at the config's
// full camera resolution (a RealSense's 640 x 480 by default), as nerp render --frames does.
struct Upload {
  httplib::MultipartFormDataItems target, current;
  sim::CameraFrame current_frame, target_frame;
};

httplib::MultipartFormDataItems parts(const std::string& dir) {
  return {{"color", read_file(dir + "/color.png"), "color.png", "image/png"},
          {"depth", read_file(dir + "/depth.png"), "depth.png", "image/png"},
          {"camera", read_file(dir + "/camera.json"), "camera.json", "application/json"}};
}

std::vector<Upload> make_uploads(const Args& a, const plan::PlanSettings& st,
                                 const std::string& scratch) {
  sim::DatasetReader data(a.data);
  NERP_CHECK(data.size() > 0, a.data + ": the dataset holds no problems");
  std::vector<Upload> out;
  for (int i = 0; i < a.problems; ++i) {
    const sim::Problem p = data.load(i % data.size());
    NERP_CHECK(!p.observations.empty(), a.data + ": a problem without a camera pose");
    const sim::RayCastCamera cam(st.episode.view.camera, p.observations[0].camera_pose);
    sim::FrameWriteOptions o;
    o.base_from_camera = p.observations[0].camera_pose;
    const std::string dir = scratch + "/" + std::to_string(i);
    sim::write_frame_folder(dir + "/target", cam.render(sim::build_world(p.scene, p.scene.target)),
                            o);
    sim::write_frame_folder(dir + "/initial",
                            cam.render(sim::build_world(p.scene, p.scene.initial)), o);
    Upload u;
    u.target = parts(dir + "/target");
    u.current = parts(dir + "/initial");
    u.target_frame = sim::read_frame_folder(dir + "/target");
    u.current_frame = sim::read_frame_folder(dir + "/initial");
    out.push_back(std::move(u));
  }
  return out;
}

// A client's session: the target once, then `steps` steps on the same current frame, each
// reported as executed (so the horizon, not the failure limit, bounds the loop). Step times in
// seconds, appended under the lock.
void client(int port, const Upload& u, int steps, std::mutex& m, std::vector<double>& times) {
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(60, 0);
  const auto created = c.Post("/sessions", u.target);
  NERP_CHECK(created && created->status == 201,
             "bench serve: POST /sessions failed" +
                 (created ? ": " + created->body : std::string(" (no answer)")));
  const std::string id = nlohmann::json::parse(created->body)["session"];
  for (int k = 0; k < steps; ++k) {
    httplib::MultipartFormDataItems items = u.current;
    if (k > 0) items.push_back({"last_execution", "ok", "", ""});
    const auto t0 = Clock::now();
    const auto r = c.Post(("/sessions/" + id + "/step").c_str(), items);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    NERP_CHECK(r && r->status == 200,
               "bench serve: step failed" + (r ? ": " + r->body : std::string(" (no answer)")));
    if (nlohmann::json::parse(r->body)["status"] == "stop") break;
    const std::lock_guard<std::mutex> lock(m);
    times.push_back(s);
  }
  c.Delete(("/sessions/" + id).c_str());
}

void run_bench(const Args& a) {
  NERP_CHECK(a.problems >= 1 && a.steps >= 1, "--problems and --steps must be >= 1");
  for (int s : a.sessions) NERP_CHECK(s >= 1 && s <= 16, "--sessions: expected 1 to 16 each");
  const plan::PlanSettings st = plan::PlanSettings::load(a.config, a.overrides);
  const GemmPeak peak = measure_gemm_peak();
  const std::string scratch =
      (fs::temp_directory_path() / ("nerp-bench-serve-" + std::to_string(::getpid()))).string();
  fs::create_directories(scratch);
  struct Cleanup {
    std::string dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{scratch};
  const std::vector<Upload> uploads = make_uploads(a, st, scratch);
  const int workers = *std::max_element(a.sessions.begin(), a.sessions.end());
  plan::ServiceOptions o;
  o.workers = workers;
  plan::PlanningService service(a.model, a.collision, st, o);
  std::printf(
      "%s: bench serve, %d problem(s) of %s at %dx%d, %d step(s) per session, %d "
      "planner(s)\n  GEMM peak %s\n",
      version_string().c_str(), a.problems, a.data.c_str(), st.episode.view.camera.width,
      st.episode.view.camera.height, a.steps, workers, peak.describe().c_str());

  // The same decisions in-process, without HTTP or PNG decoding: the service's own floor.
  std::vector<double> direct;
  {
    plan::FramePlanner fp(a.model, a.collision, st);
    for (const Upload& u : uploads) {
      const plan::FrameTarget t = fp.perceive_target(u.target_frame, "target");
      plan::SessionState s;
      s.seed = st.seed;
      for (int k = 0; k < a.steps; ++k) {
        const auto t0 = Clock::now();
        const plan::FrameAction act =
            fp.decide(t, u.current_frame, "current", s,
                      k ? plan::LastExecution::kOk : plan::LastExecution::kNone);
        if (act.stop()) break;
        direct.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      }
    }
  }

  httplib::Server svr;
  svr.new_task_queue = [workers] {
    return new httplib::ThreadPool(static_cast<size_t>(workers + 2));
  };
  add_service_routes(svr, service);
  const int port = svr.bind_to_any_port("127.0.0.1");
  NERP_CHECK(port > 0, "bench serve: cannot listen on a localhost port");
  std::thread server([&] { svr.listen_after_bind(); });
  std::printf("  %-28s %8s %10s %10s %12s\n", "", "steps", "median s", "p90 s", "steps / s");
  auto row = [&](const std::string& name, std::vector<double> t, double wall) {
    std::sort(t.begin(), t.end());
    const double p90 = t.empty() ? 0 : t[std::min(t.size() - 1, t.size() * 9 / 10)];
    std::printf("  %-28s %8zu %10.3f %10.3f %12.2f\n", name.c_str(), t.size(),
                t.empty() ? 0.0 : median(t), p90, wall > 0 ? t.size() / wall : 0.0);
  };
  double direct_sum = 0;
  for (double d : direct) direct_sum += d;
  row("in-process decide", direct, direct_sum);
  for (const int n : a.sessions) {
    std::vector<double> times;
    std::mutex m;
    const auto t0 = Clock::now();
    for (std::size_t first = 0; first < uploads.size(); first += static_cast<std::size_t>(n)) {
      std::vector<std::thread> clients;
      for (std::size_t k = first; k < std::min(uploads.size(), first + n); ++k)
        clients.emplace_back([&, k] { client(port, uploads[k], a.steps, m, times); });
      for (std::thread& c : clients) c.join();
    }
    row("HTTP, " + std::to_string(n) + " session(s) at once", times,
        std::chrono::duration<double>(Clock::now() - t0).count());
  }
  svr.stop();
  server.join();
  std::printf(
      "  (HTTP rows: from the client's request to the parsed answer, frame decoding and "
      "perception included)\n");
}

}  // namespace

void register_bench_serve(CLI::App& bench) {
  auto a = std::make_shared<Args>();
  CLI::App* c = bench.add_subcommand(
      "serve",
      "Time nerp serve's steps as a client sees them: frames of --data's problems rendered at the "
      "config's camera resolution and uploaded as PNGs to nerp serve's routes (in this process, "
      "on a free localhost port), with 1 and more sessions stepping at once; prints the median "
      "and p90 step time, steps/s, the in-process decision on the same frames and the GEMM peak.");
  c->add_option("--model", a->model, "Core-model run or model folder")->required();
  c->add_option("--collision", a->collision, "Collision-net run or model folder");
  c->add_option("--config", a->config, "Plan config (e.g. configs/plan/nerp.yaml)");
  c->add_option("--data", a->data, "Dataset folder whose problems give the frames")->required();
  c->add_option("--problems", a->problems, "Problems (sessions) per row")->capture_default_str();
  c->add_option("--steps", a->steps, "Steps per session")->capture_default_str();
  c->add_option("--sessions", a->sessions, "Sessions stepping at once, one row each")
      ->capture_default_str();
  c->add_option("overrides", a->overrides, "Config overrides key.sub=value");
  c->callback([a] { run_bench(*a); });
}

}  // namespace nerp::cli
