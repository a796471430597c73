// afsd-web's HTTP routes (docs/web.md): the page and its assets, the JSON API, the event stream,
// the operating map, /metrics and, when allowed, the commands.
#pragma once

#include <httplib.h>

#include <string>

#include "tools/command_client.hpp"
#include "tools/web/live_map.hpp"
#include "tools/web/rig_state.hpp"

namespace afsd::web {

struct ServerOptions {
  // Null: read-only; every command is refused and the page shows no controls.
  tools::CommandClient* commands = nullptr;
  std::string token;   // compared with the X-Afsd-Token header of every command
  std::string sender;  // the commands' sender name, as the daemon logs it
  double command_timeout_s = 5.0;
  bool allow_remote = false;  // false: requests must name this host in their Host header
  long domain_id = 0;
};

// The header the page sends the token in.
inline constexpr const char* kTokenHeader = "X-Afsd-Token";
// Event streams at once; each holds one of the server's threads.
inline constexpr int kMaxStreams = 16;

void add_routes(httplib::Server& server, RigState& state, LiveMap& map, const ServerOptions& options);

}  // namespace afsd::web
