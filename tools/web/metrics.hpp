// /metrics: the rig in the Prometheus text exposition format, from what afsd-web has seen
// (docs/web.md lists the names). Base units (seconds, meters, grams, radians per second, ratios),
// _total for counters. Families whose topic has not arrived yet are left out.
#pragma once

#include <string>

#include "tools/web/rig_state.hpp"

namespace afsd::web {

std::string prometheus_text(const RigSnapshot& snapshot);

}  // namespace afsd::web
