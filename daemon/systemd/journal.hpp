// The daemon's log under systemd (docs/install.md, "Logging"): when stderr is the journal's stream
// (systemd.exec(5) JOURNAL_STREAM), every line goes to journald natively, with its priority (error,
// warning, info) and, for an alarm, the fields ALARM_CODE, SEVERITY, ALARM_SOURCE and NODE_ID (the
// drive's node, for the screw and traverse), so `journalctl -u afsd-feederd -p warning` lists the
// alarms and `journalctl ALARM_CODE=0xA001` finds one. Anywhere else the log stays on stderr.
#pragma once

#include <cstdint>
#include <string_view>

#include "daemon/loop_log.hpp"

namespace afsd::systemd {

// True when stderr is the stream systemd connected to the journal.
bool stderr_is_journal();

// Makes spdlog's default logger `name`: the journal when stderr_is_journal(), else stderr.
void install_default_logger(const char* name);

// The node IDs the alarm sources "screw" and "traverse" stand for.
struct AlarmNodes {
  std::uint8_t screw = 0;
  std::uint8_t traverse = 0;
};

// Writes one of the loop's log lines: an alarm with its fields to the journal when the default
// logger is the journal's, everything else through spdlog.
void write_log_event(const daemon::LogEvent& event, const AlarmNodes& nodes);

}  // namespace afsd::systemd
