#include "plan/planning_service.h"

#include "core/log.h"

namespace nerp::plan {

class PlanningService::Lease {
 public:
  explicit Lease(PlanningService& s) : s_(s) {
    std::unique_lock<std::mutex> lock(s_.mutex_);
    s_.planner_free_.wait(lock, [&] { return !s_.free_.empty(); });
    planner_ = s_.free_.back();
    s_.free_.pop_back();
  }
  ~Lease() {
    {
      const std::lock_guard<std::mutex> lock(s_.mutex_);
      s_.free_.push_back(planner_);
    }
    s_.planner_free_.notify_one();
  }
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;
  FramePlanner& operator*() const { return *planner_; }
  FramePlanner* operator->() const { return planner_; }

 private:
  PlanningService& s_;
  FramePlanner* planner_ = nullptr;
};

PlanningService::PlanningService(const std::string& model, const std::string& collision,
                                 const PlanSettings& settings, const ServiceOptions& options)
    : settings_(settings), options_(options) {
  NERP_CHECK(options.workers >= 1 && options.workers <= 64,
             "--workers: expected 1 to 64 planners, got " + std::to_string(options.workers));
  NERP_CHECK(options.max_sessions >= 1,
             "--max-sessions: expected at least 1, got " + std::to_string(options.max_sessions));
  for (int w = 0; w < options.workers; ++w) {
    planners_.push_back(std::make_unique<FramePlanner>(model, collision, settings));
    free_.push_back(planners_.back().get());
  }
}

PlanningService::~PlanningService() = default;

nlohmann::json PlanningService::create(const sim::CameraFrame& target, const std::string& what) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (static_cast<int>(sessions_.size()) >= options_.max_sessions)
      throw ServiceError(ServiceStatus::kBusy,
                         std::to_string(sessions_.size()) +
                             " sessions are open (--max-sessions); DELETE one first");
  }
  auto s = std::make_shared<Session>();
  {
    const Lease planner(*this);
    s->target = planner->perceive_target(target, what);
  }
  s->state.seed = settings_.seed;
  s->state.table = s->target.table;
  std::string id;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    id = std::to_string(next_id_++);
    sessions_[id] = s;
  }
  const PerceivedTable& t = s->target.table;
  return {{"session", id},
          {"table", {{"size_x", t.spec.size_x}, {"size_y", t.spec.size_y}, {"inliers", t.inliers}}},
          {"target_segments", s->target.perceived.segments.size()}};
}

std::shared_ptr<PlanningService::Session> PlanningService::find(const std::string& id) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = sessions_.find(id);
  if (it == sessions_.end())
    throw ServiceError(ServiceStatus::kNotFound,
                       "no session '" + id + "' (POST /sessions with a target frame first)");
  return it->second;
}

nlohmann::json PlanningService::step(const std::string& id, const sim::CameraFrame& current,
                                     LastExecution last, const std::string& what) {
  const std::shared_ptr<Session> s = find(id);
  const std::lock_guard<std::mutex> session_lock(s->mutex);
  // The state changes only when the decision went through: a bad frame leaves it as it was.
  SessionState state = s->state;
  const Lease planner(*this);
  const FrameAction a = planner->decide(s->target, current, what, state, last);
  s->state = state;
  nlohmann::json j = action_to_json(a, s->target, planner->model_hashes());
  j["session"] = id;
  return j;
}

bool PlanningService::remove(const std::string& id) {
  const std::lock_guard<std::mutex> lock(mutex_);
  return sessions_.erase(id) > 0;
}

nlohmann::json PlanningService::health() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return {{"status", "ok"},
          {"sessions", sessions_.size()},
          {"workers", planners_.size()},
          {"nerp_version", version_string()},
          {"models", planners_.front()->model_hashes()}};
}

}  // namespace nerp::plan
