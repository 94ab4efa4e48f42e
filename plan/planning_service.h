#pragma once
// The planning service behind `nerp serve` (docs/design.md §15), free of HTTP: sessions that
// each hold a perceived target frame and a SessionState, and a pool of FramePlanners (the
// networks loaded once per worker) that the sessions' steps share. tools/cli/serve.cpp maps
// HTTP requests onto it; the Python module and tests call it directly.
//
// Concurrency: any number of threads may call it. Steps of different sessions run in parallel
// up to the pool's size (each takes a planner for the step); steps of one session run one at a
// time, in the order they take the session's lock.
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "plan/frame_session.h"

namespace nerp::plan {

// What went wrong, as the service's client should be told.
enum class ServiceStatus { kBadRequest = 400, kNotFound = 404, kTooLarge = 413, kBusy = 503 };

class ServiceError : public Error {
 public:
  ServiceError(ServiceStatus status, const std::string& what) : Error(what), status_(status) {}
  ServiceStatus status() const { return status_; }

 private:
  ServiceStatus status_;
};

struct ServiceOptions {
  int workers = 2;        // planners (model copies) in the pool: steps that run at once
  int max_sessions = 64;  // open sessions; more is kBusy until one is deleted
};

class PlanningService {
 public:
  // Loads `options.workers` planners. throws: nerp::Error as FramePlanner's constructor.
  PlanningService(const std::string& model, const std::string& collision,
                  const PlanSettings& settings, const ServiceOptions& options);
  ~PlanningService();

  // A new session planning towards `target` (the table estimated in it, its objects
  // segmented). Returns {"session": id, "table": {...}, "target_segments": n}.
  // throws: ServiceError kBusy with max_sessions open; nerp::Error for a frame without a table.
  nlohmann::json create(const sim::CameraFrame& target, const std::string& what);

  // One decision of session `id` from `current` (action_to_json's object, plus "session").
  // throws: ServiceError kNotFound for an unknown id; nerp::Error for a bad frame or report
  //         (FramePlanner::decide's).
  nlohmann::json step(const std::string& id, const sim::CameraFrame& current, LastExecution last,
                      const std::string& what);

  // false: no such session.
  bool remove(const std::string& id);

  // {"status": "ok", "sessions": n, "workers": w, "nerp_version", "models"}.
  nlohmann::json health() const;

 private:
  struct Session {
    std::mutex mutex;  // one step at a time
    FrameTarget target;
    SessionState state;
  };
  // A planner from the pool for one call (waits while every one is in use).
  class Lease;
  std::shared_ptr<Session> find(const std::string& id) const;

  PlanSettings settings_;
  ServiceOptions options_;
  std::vector<std::unique_ptr<FramePlanner>> planners_;
  mutable std::mutex mutex_;  // sessions_, free_, next_id_
  std::condition_variable planner_free_;
  std::vector<FramePlanner*> free_;
  std::map<std::string, std::shared_ptr<Session>> sessions_;
  std::uint64_t next_id_ = 1;
};

}  // namespace nerp::plan
