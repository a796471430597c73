// afsd-replay: a recorded CAN trace (the flight recorder's frames.log, or any candump -L log)
// through the daemon's decoders and jam supervisor (tools/replay/replayer.hpp): prints the drives'
// states, EMCYs, NMT changes, heartbeat losses and jam events as the daemon saw them, as text or
// (--json) one JSON object per line. docs/recorder.md.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "config/feeder_config.hpp"
#include "daemon/recorder/time_text.hpp"
#include "models/yaml/yaml_reader.hpp"
#include "tools/replay/candump_log.hpp"
#include "tools/replay/replayer.hpp"

namespace {

namespace fs = std::filesystem;

int run(int argc, char** argv) {
  CLI::App app{"afsd-replay: a recorded CAN trace through the daemon's decoders"};
  std::string log_path;
  std::string config_path = afsd::config::default_config_path().string();
  bool json = false;
  app.add_option("file", log_path, "candump log (a recording's frames.log)")->required();
  app.add_option("--config", config_path, "feeder config: node IDs, drive units, jam settings")->capture_default_str();
  app.add_flag("--json", json, "one JSON object per event per line, then a summary object");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "afsd-replay: %s\n", e.what());
    return 2;
  }

  std::vector<afsd::replay::LoggedFrame> frames;
  try {
    std::ifstream in(log_path);
    if (!in) {
      std::fprintf(stderr, "afsd-replay: cannot read %s\n", log_path.c_str());
      return 2;
    }
    frames = afsd::replay::read_candump_log(in, log_path);
  } catch (const afsd::replay::LogFormatError& e) {
    std::fprintf(stderr, "afsd-replay: %s\n", e.what());
    return 2;
  }
  std::optional<afsd::config::FeederConfig> config;
  try {
    config = afsd::config::load_feeder_config(config_path);
  } catch (const afsd::config::ConfigError& e) {
    std::fprintf(stderr, "afsd-replay: config: %s\n", e.what());
    return 2;
  }

  afsd::replay::Replayer replayer(*config);
  for (const auto& f : frames) replayer.feed(f);
  const auto& s = replayer.summary();

  if (json) {
    for (const auto& e : replayer.events()) {
      nlohmann::json j{{"time", afsd::recorder::iso_utc(e.time_unix_ns)},
                       {"time_unix_ns", e.time_unix_ns},
                       {"t_s", static_cast<double>(e.time_unix_ns - s.first_ns) / 1e9},
                       {"source", e.source},
                       {"event", e.kind},
                       {"text", e.text}};
      if (e.code != 0) j["code"] = e.code;
      if (!e.from.empty()) j["from"] = e.from;
      if (!e.to.empty()) j["to"] = e.to;
      std::cout << j.dump() << '\n';
    }
    std::cout << nlohmann::json{{"event", "summary"},
                                {"frames", s.frames},
                                {"tpdos", s.tpdos},
                                {"syncs", s.syncs},
                                {"emcys", s.emcys},
                                {"other_frames", s.other},
                                {"events", replayer.events().size()},
                                {"from", s.frames > 0 ? afsd::recorder::iso_utc(s.first_ns) : ""},
                                {"to", s.frames > 0 ? afsd::recorder::iso_utc(s.last_ns) : ""}}
                     .dump()
              << '\n';
    return 0;
  }

  // A recording's header, when the log is a recording's frames.log.
  const fs::path header_path = fs::path(log_path).parent_path() / "header.json";
  if (std::ifstream header_in(header_path); header_in) {
    const nlohmann::json header = nlohmann::json::parse(header_in, nullptr, false);
    if (header.is_object()) {
      std::printf("recording of %s, causes %s, config %s (%s)\n", header.value("time", "?").c_str(),
                  header.contains("causes") ? header["causes"].dump().c_str() : "?",
                  header.value("config_file", "?").c_str(), header.value("config_hash", "?").c_str());
    }
  }
  std::printf("%zu frames", s.frames);
  if (s.frames > 0) {
    std::printf(" from %s to %s (%.3f s)", afsd::recorder::iso_utc(s.first_ns).c_str(),
                afsd::recorder::iso_utc(s.last_ns).c_str(), static_cast<double>(s.last_ns - s.first_ns) / 1e9);
  }
  std::printf(": %zu TPDOs, %zu SYNCs, %zu EMCYs, %zu other\n", s.tpdos, s.syncs, s.emcys, s.other);
  for (const auto& e : replayer.events()) {
    std::printf("%+12.6f s  %-8s  %-18s  %s\n", static_cast<double>(e.time_unix_ns - s.first_ns) / 1e9,
                e.source.c_str(), e.kind.c_str(), e.text.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "afsd-replay: %s\n", e.what());
    return 1;
  }
}
