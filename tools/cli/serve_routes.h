#pragma once
// The HTTP routes of `nerp serve` on a cpp-httplib server (tools/cli/serve.cpp), shared with
// `nerp bench serve`, which runs the same server in-process and measures it as a client does.
#include "plan/planning_service.h"
// Last: httplib.h brings <resolv.h>, whose `_res` macro breaks Eigen headers included after it.
#include <httplib.h>

namespace nerp::cli {

// GET /health, POST /sessions, POST /sessions/{id}/step, DELETE /sessions/{id}, and JSON error
// bodies for every status without one. `service` must outlive the server.
void add_service_routes(httplib::Server& svr, plan::PlanningService& service);

}  // namespace nerp::cli
