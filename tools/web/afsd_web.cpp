// afsd-web: the rig in a browser. A DDS participant like afsd-monitor (the daemon stays free of
// HTTP) serving the live state, rolling graphs, alarms, the operating map with the live point, the
// DEM results, a JSON API, an event stream and /metrics (docs/web.md). Commands only with
// --allow-commands and a token; on this host only unless --allow-remote.
// Exit status: 0 stopped by SIGINT/SIGTERM, 2 bad options, config or DDS failure, 3 cannot listen.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <thread>

#include "tools/command_client.hpp"
#include "tools/dds_cli.hpp"
#include "tools/monitor_json.hpp"
#include "tools/rig_readers.hpp"
#include "tools/web/live_map.hpp"
#include "tools/web/rig_state.hpp"
#include "tools/web/web_options.hpp"
#include "tools/web/web_server.hpp"

namespace afsd {

int run(int argc, char** argv) {
  CLI::App app{"afsd-web: the afsd-feeder rig in a browser, a JSON API and Prometheus metrics"};
  tools::DdsCliOptions dds_options;
  tools::add_dds_options(app, dds_options);
  std::string listen = "127.0.0.1:8090";
  bool allow_remote = false;
  bool allow_commands = false;
  std::string token_file;
  double command_timeout_s = 5.0;
  app.add_option("--listen", listen, "ADDR:PORT to serve on (port 0: any free port, printed at start)")
      ->capture_default_str();
  app.add_flag("--allow-remote", allow_remote,
               "allow a --listen address other hosts can reach, and requests naming another host");
  app.add_flag("--allow-commands", allow_commands,
               "accept commands from the page (enable, disable, set, clear-jam, ack-alarm); needs --token-file");
  app.add_option("--token-file", token_file, "file whose first line is the token commands must carry");
  app.add_option("--command-timeout-s", command_timeout_s, "how long a command waits for the daemon and its reply")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  auto fail = [](const std::string& why) {
    std::cerr << "afsd-web: " << why << '\n';
    return 2;
  };
  std::string error;
  const auto address = web::parse_listen(listen, error);
  if (!address) return fail("--listen " + listen + ": " + error);
  if (!web::is_loopback(address->host) && !allow_remote) {
    return fail("--listen " + listen + " can be reached from other hosts; give --allow-remote to serve there");
  }
  std::string token;
  if (allow_commands) {
    if (token_file.empty()) return fail("--allow-commands needs --token-file FILE (the token commands must carry)");
    try {
      token = web::read_token_file(token_file);
    } catch (const std::exception& e) {
      return fail(e.what());
    }
  } else if (!token_file.empty()) {
    return fail("--token-file goes with --allow-commands");
  }

  tools::DdsTarget target;
  config::FeederConfig config;
  try {
    target = tools::resolve_dds_target(dds_options);
    config = config::load_feeder_config(dds_options.config_file);
  } catch (const std::exception& e) {
    return fail(e.what());
  }

  // SIGINT and SIGTERM are taken by a thread of their own (below), in no other thread.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  web::RigState state;
  web::LiveMap map(std::move(config));
  tools::RigCallbacks callbacks;
  auto feed = [&state](const char* topic) {
    return [&state, topic](const auto& sample) { state.add(topic, tools::to_json(sample)); };
  };
  callbacks.drive_state = feed("drive_state");
  callbacks.setpoint = feed("setpoint");
  callbacks.prediction = feed("prediction");
  callbacks.dem_result = feed("dem_result");
  callbacks.alarm = feed("alarm");
  callbacks.loop_health = feed("loop_health");
  callbacks.configuration = feed("configuration");
  callbacks.command_reply = feed("command_reply");

  try {
    const tools::RigReaders readers(target.domain_id, target.profile_file, "afsd-web", target.naming, callbacks,
                                    [](const std::string& why) { std::cerr << "afsd-web: " << why << '\n'; });
    if (readers.readers() == 0) return fail("no topic could be subscribed");
    std::unique_ptr<tools::CommandClient> commands;
    if (allow_commands)
      commands = std::make_unique<tools::CommandClient>(target.domain_id, target.profile_file, "afsd-web-commands",
                                                        target.naming);

    httplib::Server server;
    // Each event stream holds a thread: room for web::kMaxStreams of them beside the API's requests.
    server.new_task_queue = [] { return new httplib::ThreadPool(web::kMaxStreams + 8); };
    web::ServerOptions options{.commands = commands.get(),
                               .token = token,
                               .sender = tools::default_sender("afsd-web"),
                               .command_timeout_s = command_timeout_s,
                               .allow_remote = allow_remote,
                               .domain_id = target.domain_id};
    web::add_routes(server, state, map, options);

    const int port = address->port == 0 ? server.bind_to_any_port(address->host)
                                        : (server.bind_to_port(address->host, address->port) ? address->port : -1);
    if (port < 0) {
      std::cerr << "afsd-web: cannot listen on " << listen << '\n';
      return 3;
    }
    const bool v6 = address->host.find(':') != std::string::npos;
    std::cout << "afsd-web: listening on http://" << (v6 ? "[" : "") << address->host << (v6 ? "]" : "") << ':' << port
              << "/ (" << (commands ? "commands allowed with the token" : "read-only") << ", DDS domain "
              << target.domain_id << ")\n"
              << std::flush;

    std::thread stopper([&] {
      int signal = 0;
      sigwait(&stop_signals, &signal);
      state.stop();
      server.stop();
    });
    const bool listened = server.listen_after_bind();
    if (!listened) {
      // The server failed on its own: end the stopper's wait as a signal would.
      kill(getpid(), SIGTERM);
    }
    stopper.join();
    return listened ? 0 : 3;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

}  // namespace afsd

int main(int argc, char** argv) { return afsd::run(argc, argv); }
