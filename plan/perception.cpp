// STUB (owned by the planner work): replaced by the real implementation.
#include "plan/perception.h"
