#include "daemon/systemd/journal.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/systemd_sink.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <syslog.h>
#include <systemd/sd-journal.h>

#include <cinttypes>
#include <cstdio>
#include <cstdlib>

namespace afsd::systemd {
namespace {

bool g_journal = false;

int priority_of(daemon::LogEvent::Level level) {
  switch (level) {
    case daemon::LogEvent::Level::kError: return LOG_ERR;
    case daemon::LogEvent::Level::kWarning: return LOG_WARNING;
    case daemon::LogEvent::Level::kInfo: break;
  }
  return LOG_INFO;
}

}  // namespace

// systemd.exec(5): JOURNAL_STREAM is "DEVICE:INODE" of the stream it gave the service; a match with
// stderr means nobody redirected it since.
bool stderr_is_journal() {
  const char* stream = std::getenv("JOURNAL_STREAM");
  if (stream == nullptr) return false;
  std::uintmax_t device = 0;
  std::uintmax_t inode = 0;
  if (std::sscanf(stream, "%" SCNuMAX ":%" SCNuMAX, &device, &inode) != 2) return false;
  struct stat st {};
  if (fstat(2, &st) != 0) return false;
  return st.st_dev == device && st.st_ino == inode;
}

// Thread-safe sinks: the DEM thread logs too.
void install_default_logger(const char* name) {
  g_journal = stderr_is_journal();
  if (g_journal) {
    spdlog::set_default_logger(spdlog::create<spdlog::sinks::systemd_sink_mt>(name, name));
  } else {
    spdlog::set_default_logger(spdlog::stderr_color_mt(name));
  }
}

void write_log_event(const daemon::LogEvent& e, const AlarmNodes& nodes) {
  if (g_journal && e.alarm_code != 0) {
    const std::string_view source = e.alarm_source.view();
    const unsigned node = source == "screw" ? nodes.screw : source == "traverse" ? nodes.traverse : 0;
    const int priority = priority_of(e.level);
    const char* severity = dds::to_string(e.alarm_severity);
    const int rc = node != 0
                       ? sd_journal_send("MESSAGE=%s", e.text.data, "PRIORITY=%d", priority, "ALARM_CODE=0x%04X",
                                         e.alarm_code, "SEVERITY=%s", severity, "ALARM_SOURCE=%s", e.alarm_source.data,
                                         "NODE_ID=%u", node, "SYSLOG_IDENTIFIER=afsd-feederd", nullptr)
                       : sd_journal_send("MESSAGE=%s", e.text.data, "PRIORITY=%d", priority, "ALARM_CODE=0x%04X",
                                         e.alarm_code, "SEVERITY=%s", severity, "ALARM_SOURCE=%s", e.alarm_source.data,
                                         "SYSLOG_IDENTIFIER=afsd-feederd", nullptr);
    if (rc >= 0) return;
    // The journal refused it: the line still goes out through spdlog (without the fields).
  }
  switch (e.level) {
    case daemon::LogEvent::Level::kInfo: spdlog::info("{}", e.text.data); break;
    case daemon::LogEvent::Level::kWarning: spdlog::warn("{}", e.text.data); break;
    case daemon::LogEvent::Level::kError: spdlog::error("{}", e.text.data); break;
  }
}

}  // namespace afsd::systemd
