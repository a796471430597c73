#include "tools/web/web_server.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "tools/monitor_json.hpp"
#include "tools/web/metrics.hpp"
#include "tools/web/web_assets.hpp"
#include "tools/web/web_options.hpp"

namespace afsd::web {

namespace {

using nlohmann::json;

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

void send_json(httplib::Response& res, const json& j, int status = 200) {
  res.status = status;
  res.set_content(dump(j), "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& message) {
  send_json(res, {{"error", message}}, status);
}

std::string content_type(std::string_view name) {
  if (name.ends_with(".html")) return "text/html; charset=utf-8";
  if (name.ends_with(".js")) return "text/javascript; charset=utf-8";
  if (name.ends_with(".css")) return "text/css; charset=utf-8";
  if (name.ends_with(".svg")) return "image/svg+xml";
  return "application/octet-stream";
}

// A number in the command's body, if given; throws std::invalid_argument when it is not a number.
std::optional<double> number_field(const json& body, const char* key) {
  const auto at = body.find(key);
  if (at == body.end() || at->is_null()) return std::nullopt;
  if (!at->is_number()) throw std::invalid_argument(std::string(key) + ": expected a number");
  return at->get<double>();
}

// The command a request body names: afsd-cmd's subcommands and option names (docs/web.md).
// Throws std::invalid_argument naming what is wrong. The daemon validates the values themselves.
msg::FeederCommand command_of(const json& body) {
  if (!body.is_object() || !body.contains("command") || !body["command"].is_string()) {
    throw std::invalid_argument(
        "command: expected {\"command\": \"enable\" | \"disable\" | \"set\" | "
        "\"clear-jam\" | \"ack-alarm\", ...}");
  }
  const std::string name = body["command"];
  if (name == "enable") return tools::enable_command();
  if (name == "disable") return tools::disable_command();
  if (name == "clear-jam") return tools::clear_jam_command();
  if (name == "ack-alarm") {
    const std::optional<double> code = number_field(body, "code");
    if (code && (*code < 0 || *code > 0xffffffff || *code != std::floor(*code))) {
      throw std::invalid_argument("code: expected an alarm code from 0 (all) to 0xFFFFFFFF");
    }
    return tools::ack_alarm_command(static_cast<std::uint32_t>(code.value_or(0)));
  }
  if (name == "set") {
    const auto omega = number_field(body, "omega_rpm");
    const auto mfr = number_field(body, "mfr_g_s");
    const auto u = number_field(body, "u_mm_s");
    if (omega && mfr) throw std::invalid_argument("omega_rpm: give omega_rpm or mfr_g_s, not both");
    if (!omega && !mfr && !u) throw std::invalid_argument("set: give omega_rpm, mfr_g_s and/or u_mm_s");
    return tools::set_command(omega, mfr, u);
  }
  throw std::invalid_argument("command: '" + name + "' is none of enable, disable, set, clear-jam, ack-alarm");
}

void handle_command(const httplib::Request& req, httplib::Response& res, const ServerOptions& options) {
  if (options.commands == nullptr) {
    send_error(res, 403, "read-only: afsd-web was started without --allow-commands");
    return;
  }
  if (!req.has_header(kTokenHeader) || !constant_time_equal(req.get_header_value(kTokenHeader), options.token)) {
    send_error(res, 401,
               std::string("no valid token: send the token of --token-file in the ") + kTokenHeader + " header");
    return;
  }
  msg::FeederCommand command;
  try {
    command = command_of(json::parse(req.body));
  } catch (const std::exception& e) {
    send_error(res, 400, e.what());
    return;
  }
  const auto outcome =
      options.commands->send(command, options.sender, std::chrono::duration<double>(options.command_timeout_s));
  using Status = tools::CommandOutcome::Status;
  switch (outcome.status) {
    case Status::kReplied: send_json(res, tools::to_json(*outcome.reply)); return;
    case Status::kNoDaemon: send_error(res, 504, "no afsd-feederd on the DDS domain"); return;
    case Status::kNoReply: send_error(res, 504, "no reply from afsd-feederd in time"); return;
    case Status::kNotSent: send_error(res, 500, "DDS refused to send the command"); return;
  }
}

}  // namespace

void add_routes(httplib::Server& server, RigState& state, LiveMap& map, const ServerOptions& options) {
  // Every response: no framing by other sites, nothing loaded from elsewhere (the page needs no
  // network), no guessing of types.
  server.set_default_headers({{"Content-Security-Policy",
                               "default-src 'self'; img-src 'self' blob: data:; "
                               "frame-ancestors 'none'"},
                              {"X-Content-Type-Options", "nosniff"},
                              {"Cache-Control", "no-store"}});
  if (!options.allow_remote) {
    server.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
      if (host_header_is_local(req.get_header_value("Host"))) return httplib::Server::HandlerResponse::Unhandled;
      send_error(res, 403, "Host header names another host; afsd-web serves this host only (see --allow-remote)");
      return httplib::Server::HandlerResponse::Handled;
    });
  }

  for (const Asset& asset : assets()) {
    std::string path = "/";  // index.html is the page itself
    if (asset.name != "index.html") path.append(asset.name);
    server.Get(path, [asset](const httplib::Request&, httplib::Response& res) {
      res.set_content(asset.bytes.data(), asset.bytes.size(), content_type(asset.name).c_str());
    });
  }

  server.Get("/api/info", [&options](const httplib::Request&, httplib::Response& res) {
    send_json(res, {{"program", "afsd-web"},
                    {"commands_allowed", options.commands != nullptr},
                    {"token_header", kTokenHeader},
                    {"domain_id", options.domain_id}});
  });
  server.Get("/api/state",
             [&state](const httplib::Request&, httplib::Response& res) { send_json(res, state.snapshot().state); });
  server.Get("/api/alarms",
             [&state](const httplib::Request&, httplib::Response& res) { send_json(res, state.snapshot().alarms); });
  server.Get("/api/dem",
             [&state](const httplib::Request&, httplib::Response& res) { send_json(res, state.snapshot().dem); });
  server.Get("/api/history",
             [&state](const httplib::Request&, httplib::Response& res) { send_json(res, state.history()); });
  server.Get("/metrics", [&state](const httplib::Request&, httplib::Response& res) {
    res.set_content(prometheus_text(state.snapshot()), "text/plain; version=0.0.4; charset=utf-8");
  });

  server.Get("/api/map", [&state, &map](const httplib::Request&, httplib::Response& res) {
    const RigSnapshot s = state.snapshot();
    try {
      const auto picture = map.picture(s.state, s.dem);
      if (!picture) {
        send_error(res, 503, "no configuration and prediction from afsd-feederd yet");
        return;
      }
      json j = picture->placement;
      j["svg"] = picture->svg;
      send_json(res, j);
    } catch (const std::exception& e) {
      send_error(res, 500, std::string("the map cannot be drawn: ") + e.what());
    }
  });

  auto streams = std::make_shared<std::atomic<int>>(0);
  server.Get("/api/events", [&state, streams](const httplib::Request&, httplib::Response& res) {
    if (streams->fetch_add(1) >= kMaxStreams) {
      streams->fetch_sub(1);
      send_error(res, 503, "too many event streams open");
      return;
    }
    auto cursor = std::make_shared<std::uint64_t>(state.next_event());
    res.set_chunked_content_provider(
        "text/event-stream",
        [&state, cursor](std::size_t, httplib::DataSink& sink) {
          if (state.stopped()) {
            sink.done();
            return true;
          }
          std::string text = state.events_from(*cursor, std::chrono::milliseconds(1000));
          // A comment when nothing came: a client that has gone is noticed by the failed write.
          if (text.empty()) text = ": keep-alive\n\n";
          return sink.write(text.data(), text.size());
        },
        [streams](bool) { streams->fetch_sub(1); });
  });

  server.Post("/api/command",
              [&options](const httplib::Request& req, httplib::Response& res) { handle_command(req, res, options); });
}

}  // namespace afsd::web
