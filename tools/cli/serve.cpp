// nerp serve: the planning service over HTTP/JSON (cpp-httplib), for a robot's loop in another
// process or language. The HTTP edge only: requests become plan::PlanningService calls
// (plan/planning_service.h), its answers and errors become JSON responses.
//
//   GET    /health                        {"status": "ok", "sessions", "workers", ...}
//   POST   /sessions                      the target frame -> {"session": id, "table", ...}
//   POST   /sessions/{id}/step            the current frame + last_execution -> the action
//   DELETE /sessions/{id}                 {"deleted": id}
//
// A frame is sent as multipart/form-data with the parts `color` (PNG), `depth` (16-bit PNG)
// and `camera` (camera.json's text), or as JSON {"frame": "FOLDER"} naming a frame folder on
// the server's disk; a step adds `last_execution` (ok | failed | none) as a part or a key.
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/log.h"
#include "plan/plan_settings.h"
#include "plan/planning_service.h"
#include "serve_routes.h"
#include "sim/frame_folder.h"
#include "subcommands.h"

namespace nerp::cli {
namespace {

using nlohmann::json;

struct Args {
  std::string model, collision, config, host = "127.0.0.1";
  int port = 8765, workers = 2, max_sessions = 64;
  double max_body_mb = 32;
  std::vector<std::string> overrides;
};

void reply(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(2) + "\n", "application/json");
}

void reply_error(httplib::Response& res, int status, const std::string& message) {
  reply(res, status, json{{"error", message}, {"status", status}});
}

// The request's JSON body (an empty body is {}); throws ServiceError 400 when it does not parse.
json body_json(const httplib::Request& req) {
  if (req.body.empty()) return json::object();
  const json j = json::parse(req.body, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw plan::ServiceError(plan::ServiceStatus::kBadRequest,
                             "request body: expected a JSON object (or multipart/form-data "
                             "with the parts color, depth and camera)");
  return j;
}

// The frame a request carries (multipart parts, or a folder named in the JSON body).
sim::CameraFrame request_frame(const httplib::Request& req, const json& body) {
  if (req.is_multipart_form_data()) {
    for (const char* part : {"color", "depth", "camera"})
      if (!req.has_file(part))
        throw plan::ServiceError(plan::ServiceStatus::kBadRequest,
                                 std::string("request: no part '") + part +
                                     "' (a frame is sent as the parts color, depth, camera)");
    sim::FrameFiles f;
    f.color_png = req.get_file_value("color").content;
    f.depth_png = req.get_file_value("depth").content;
    f.camera_json = req.get_file_value("camera").content;
    f.color_name = "request part 'color'";
    f.depth_name = "request part 'depth'";
    f.camera_name = "request part 'camera'";
    return sim::parse_frame(f);
  }
  if (!body.contains("frame") || !body["frame"].is_string())
    throw plan::ServiceError(plan::ServiceStatus::kBadRequest,
                             "request body: expected {\"frame\": \"FOLDER\"} (a frame folder on "
                             "the server) or multipart parts color, depth, camera");
  return plan::read_frame(body["frame"].get<std::string>());
}

plan::LastExecution request_last(const httplib::Request& req, const json& body) {
  std::string v = "none";
  if (req.is_multipart_form_data() && req.has_file("last_execution"))
    v = req.get_file_value("last_execution").content;
  else if (body.contains("last_execution") && body["last_execution"].is_string())
    v = body["last_execution"].get<std::string>();
  else if (body.contains("last_execution"))
    throw plan::ServiceError(plan::ServiceStatus::kBadRequest,
                             "request body: last_execution: expected \"ok\", \"failed\" or "
                             "\"none\"");
  return plan::parse_last_execution(v, "last_execution");
}

// Runs a handler, turning what it throws into a JSON error response (never a crash).
template <class F>
void guarded(httplib::Response& res, F&& f) {
  try {
    f();
  } catch (const plan::ServiceError& e) {
    reply_error(res, static_cast<int>(e.status()), e.what());
  } catch (const Error& e) {
    reply_error(res, 400, e.what());
  } catch (const std::bad_alloc&) {
    reply_error(res, 413, "out of memory decoding the request");
  } catch (const std::exception& e) {
    reply_error(res, 500, std::string("internal error: ") + e.what());
  }
}

}  // namespace

void add_service_routes(httplib::Server& svr, plan::PlanningService& service) {
  svr.Get("/health", [&](const httplib::Request&, httplib::Response& res) {
    guarded(res, [&] { reply(res, 200, service.health()); });
  });
  svr.Post("/sessions", [&](const httplib::Request& req, httplib::Response& res) {
    guarded(res, [&] {
      const json body = req.is_multipart_form_data() ? json::object() : body_json(req);
      reply(res, 201, service.create(request_frame(req, body), "target frame"));
    });
  });
  svr.Post(R"(/sessions/([^/]+)/step)", [&](const httplib::Request& req, httplib::Response& res) {
    guarded(res, [&] {
      const json body = req.is_multipart_form_data() ? json::object() : body_json(req);
      const plan::LastExecution last = request_last(req, body);
      reply(res, 200,
            service.step(req.matches[1], request_frame(req, body), last, "current frame"));
    });
  });
  svr.Delete(R"(/sessions/([^/]+))", [&](const httplib::Request& req, httplib::Response& res) {
    guarded(res, [&] {
      const std::string id = req.matches[1];
      if (!service.remove(id))
        throw plan::ServiceError(plan::ServiceStatus::kNotFound, "no session '" + id + "'");
      reply(res, 200, json{{"deleted", id}});
    });
  });
  // Statuses without a handler's body (unknown routes, a body over the limit): JSON too.
  svr.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    const std::string why = res.status == 404   ? "no route " + req.method + " " + req.path
                            : res.status == 413 ? "request body larger than --max-body-mb"
                                                : "HTTP status " + std::to_string(res.status);
    reply_error(res, res.status, why);
  });
}

namespace {

void serve(const Args& a) {
  Config resolved;
  const plan::PlanSettings st = plan::PlanSettings::load(a.config, a.overrides, &resolved);
  NERP_CHECK(a.max_body_mb > 0 && a.max_body_mb <= 4096,
             "--max-body-mb: expected (0, 4096], got " + std::to_string(a.max_body_mb));
  NERP_CHECK(a.port >= 0 && a.port <= 65535,
             "--port: expected 0 to 65535, got " + std::to_string(a.port));
  plan::ServiceOptions o;
  o.workers = a.workers;
  o.max_sessions = a.max_sessions;
  plan::PlanningService service(a.model, a.collision, st, o);

  // Ctrl-C and kill stop the server cleanly: the signals are taken by one thread (sigwait),
  // blocked in every other (the server's threads inherit the mask).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  httplib::Server svr;
  const int threads = a.workers + 2;
  svr.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
  svr.set_payload_max_length(static_cast<std::size_t>(a.max_body_mb * 1024 * 1024));
  add_service_routes(svr, service);
  int port = a.port;
  if (port == 0)
    port = svr.bind_to_any_port(a.host);
  else if (!svr.bind_to_port(a.host, port))
    port = -1;
  NERP_CHECK(port > 0, "--host " + a.host + " --port " + std::to_string(a.port) +
                           ": cannot listen there (in use, or not an address of this machine)");
  std::thread waiter([&] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    svr.stop();
  });
  std::printf("nerp serve: listening on http://%s:%d (%d planners, models %s); Ctrl-C stops\n",
              a.host.c_str(), port, a.workers, a.model.c_str());
  std::fflush(stdout);
  svr.listen_after_bind();
  if (svr.is_running()) svr.stop();
  pthread_kill(waiter.native_handle(), SIGTERM);  // when listening ended by itself
  waiter.join();
  std::printf("nerp serve: stopped\n");
}

}  // namespace

void register_serve(CLI::App& app) {
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "serve",
      "Serve the planner over HTTP/JSON for a robot's loop: the networks are loaded once, each "
      "session holds a target frame and plans one decision per current frame. Routes: GET "
      "/health; POST /sessions (the target frame) -> {session}; POST /sessions/ID/step (the "
      "current frame, last_execution ok|failed|none) -> the action, as nerp plan --current "
      "writes it to action.json; DELETE /sessions/ID. A frame is multipart/form-data with the "
      "parts color (PNG), depth (16-bit PNG) and camera (camera.json), or JSON {\"frame\": "
      "\"FOLDER\"} naming a frame folder on the server. Errors are JSON {\"error\": ...} with "
      "400 (bad request or frame), 404 (unknown session or route), 413 (body too large), 503 "
      "(too many sessions).");
  c->add_option("--model", a->model, "Core-model run or model folder")->required();
  c->add_option("--collision", a->collision, "Collision-net run or model folder");
  c->add_option("--config", a->config, "Plan config (e.g. configs/plan/nerp.yaml)");
  c->add_option("--host", a->host,
                "Address to listen on (127.0.0.1: this machine only; 0.0.0.0 exposes the "
                "service, which also reads frame folders named in requests, to the network)")
      ->capture_default_str();
  c->add_option("--port", a->port, "Port (0: any free one, printed)")->capture_default_str();
  c->add_option("--workers", a->workers,
                "Planners (model copies): steps of different sessions that run at once")
      ->capture_default_str();
  c->add_option("--max-sessions", a->max_sessions, "Open sessions at most")->capture_default_str();
  c->add_option("--max-body-mb", a->max_body_mb, "Largest request body, MiB (413 beyond)")
      ->capture_default_str();
  c->add_option("overrides", a->overrides, "Config overrides key.sub=value");
  c->callback([a] { serve(*a); });
}

}  // namespace nerp::cli
