#include "tools/replay/replayer.hpp"

#include <cstdio>
#include <optional>

#include "daemon/alarm_codes.hpp"
#include "daemon/control/jam_supervisor.hpp"
#include "daemon/loop_parameters.hpp"
#include "drivers/asda_a2/asda_a2.hpp"
#include "drivers/from_config.hpp"

namespace afsd::replay {

namespace {

canopen::TimePoint time_point(std::int64_t unix_ns) {
  return canopen::TimePoint(std::chrono::duration_cast<canopen::Clock::duration>(std::chrono::nanoseconds(unix_ns)));
}

std::string hex4(std::uint32_t code) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%04X", code);
  return text;
}

}  // namespace

// One drive as the daemon's LoopDrive sees it: the same decoding (AsdaA2Drive's TPDOs), the events
// reported instead of acted on.
class ReplayDrive final : public asda_a2::AsdaA2Drive {
 public:
  ReplayDrive(std::vector<ReplayEvent>& events, std::string role, canopen::NodeId node, const asda_a2::Profile& p)
      : AsdaA2Drive(node, p), events_(events), role_(std::move(role)) {
    // The target velocity's place in RPDO1, to read the daemon's command back from the trace.
    for (const canopen::PdoMapping& m : asda_a2::pdo_layout(p).rpdos) {
      if (m.number != 1 || !m.enabled) continue;
      for (std::uint8_t i = 0; i < m.count; ++i) {
        if (m.entries[i].index == 0x60FF) {
          rpdo1_ = m;
          target_entry_ = i;
        }
      }
    }
  }

  const std::string& role() const { return role_; }
  std::int64_t now_ns = 0;
  bool overload_emcy = false;  // as LoopDrive: an overload EMCY since the last EMCY reset
  double commanded_rpm = 0.0;  // the last RPDO1 target the daemon sent
  std::optional<std::int64_t> last_heartbeat_ns;
  bool heartbeat_lost = false;
  std::optional<canopen::NmtState> nmt;

  bool overloaded() const { return overload_emcy || (alarm() != nullptr && alarm()->jam_signature); }

  void take_rpdo1(const can::Frame& frame) {
    if (!rpdo1_) return;
    std::uint32_t values[8] = {};
    if (!canopen::unpack_pdo(*rpdo1_, frame, values)) return;
    commanded_rpm = asda_a2::units_to_output_rpm(profile(), static_cast<std::int32_t>(values[target_entry_]));
  }

  void report(std::string kind, std::string text, std::uint32_t code = 0, std::string from = {}, std::string to = {}) {
    events_.push_back({now_ns, role_, std::move(kind), std::move(text), code, std::move(from), std::move(to)});
  }

 protected:
  void on_state_change(ds402::State previous, ds402::State current, canopen::TimePoint) noexcept override {
    report("state", std::string(ds402::to_string(previous)) + " -> " + ds402::to_string(current), 0,
           ds402::to_string(previous), ds402::to_string(current));
  }
  void on_error_code(std::uint16_t previous, std::uint16_t current, canopen::TimePoint) noexcept override {
    const asda_a2::Alarm* a = asda_a2::find_alarm(current);
    report("error_code",
           "0x603F " + hex4(previous) + " -> " + hex4(current) +
               (current == 0   ? std::string(" (no error)")
                : a != nullptr ? std::string(" ") + a->id + " " + a->name
                               : " (not in the ASD-A2 table)"),
           current);
  }

 private:
  std::vector<ReplayEvent>& events_;
  std::string role_;
  std::optional<canopen::PdoMapping> rpdo1_;
  std::uint8_t target_entry_ = 0;
};

struct Replayer::Impl {
  Impl(const config::FeederConfig& config, std::vector<ReplayEvent>& events)
      : screw(events, "screw", static_cast<canopen::NodeId>(config.screw_drive.node_id),
              drivers::screw_profile(config)),
        traverse(events, "traverse", static_cast<canopen::NodeId>(config.traverse_drive.node_id),
                 drivers::traverse_profile(config)),
        jam(daemon::make_loop_parameters(config, 1).jam),
        heartbeat_timeout_ns(config.canopen.heartbeat_producer_period_ms > 0
                                 ? config.canopen.heartbeat_consumer_timeout_ms * 1'000'000LL
                                 : 0) {}

  ReplayDrive* drive(canopen::NodeId node) {
    if (node == screw.node_id()) return &screw;
    if (node == traverse.node_id()) return &traverse;
    return nullptr;
  }

  ReplayDrive screw;
  ReplayDrive traverse;
  control::JamSupervisor jam;
  std::int64_t heartbeat_timeout_ns;
  std::optional<std::int64_t> last_sync_ns;
  // The screw's target as it stood at the last SYNC: the command the daemon's cycle that read that
  // SYNC's TPDOs judged them against (its own RPDO, the cycle's output, follows them in the trace).
  double screw_commanded_at_last_sync_rpm = 0.0;
};

Replayer::Replayer(const config::FeederConfig& config) : impl_(std::make_unique<Impl>(config, events_)) {}
Replayer::~Replayer() = default;

void Replayer::feed(const LoggedFrame& logged) {
  const can::Frame& f = logged.frame;
  const std::int64_t t = logged.time_unix_ns;
  if (summary_.frames++ == 0) summary_.first_ns = t;
  summary_.last_ns = t;
  Impl& d = *impl_;
  d.screw.now_ns = d.traverse.now_ns = t;

  // A heartbeat lost between the previous frame and this one is reported at the moment it was due.
  for (ReplayDrive* drive : {&d.screw, &d.traverse}) {
    if (d.heartbeat_timeout_ns == 0 || !drive->last_heartbeat_ns || drive->heartbeat_lost) continue;
    const std::int64_t due = *drive->last_heartbeat_ns + d.heartbeat_timeout_ns;
    if (t > due) {
      drive->heartbeat_lost = true;
      drive->now_ns = due;
      drive->report("heartbeat_lost",
                    "no heartbeat for " + std::to_string(d.heartbeat_timeout_ns / 1'000'000) +
                        " ms (canopen.heartbeat_consumer_timeout_ms)",
                    daemon::alarm_code::kHeartbeatLost);
      drive->now_ns = t;
    }
  }
  if (f.extended || f.rtr) {
    ++summary_.other;
    return;
  }
  const std::uint32_t function = f.id & 0x780;
  const auto node = static_cast<canopen::NodeId>(f.id & 0x7F);

  if (f.id == canopen::kNmtCobId) {
    if (const auto nmt = canopen::decode_nmt(f)) {
      ReplayDrive* target = d.drive(nmt->node);
      events_.push_back({t,
                         target != nullptr ? target->role() : "master",
                         "nmt_command",
                         std::string("NMT ") + canopen::to_string(nmt->command) + " to " +
                             (nmt->node == 0 ? std::string("all nodes") : "node " + std::to_string(nmt->node)),
                         0,
                         {},
                         {}});
    }
    return;
  }
  if (canopen::is_sync(f)) {
    ++summary_.syncs;
    // The TPDOs after it are the drives' state at this SYNC, as in the daemon (plausibility's time).
    d.screw.on_sync(time_point(t));
    d.traverse.on_sync(time_point(t));
    const double dt_s = d.last_sync_ns ? static_cast<double>(t - *d.last_sync_ns) / 1e9 : 0.0;
    d.last_sync_ns = t;
    control::JamInputs in;
    in.screw_torque_percent = d.screw.actual_torque_percent();
    in.screw_omega_rpm = d.screw.actual_output_rpm();
    in.omega_cmd_rpm = d.screw_commanded_at_last_sync_rpm;
    in.overload_alarm = d.screw.overloaded();
    in.drive_faulted = d.screw.state() == ds402::State::kFault;
    in.feeding = in.omega_cmd_rpm > 0.0;
    d.screw_commanded_at_last_sync_rpm = d.screw.commanded_rpm;
    const control::JamOutputs out = d.jam.update(in, dt_s);
    char text[224];
    switch (out.event) {
      case control::JamEvent::kDetected:
        std::snprintf(text, sizeof text, "jam detected (%s) at omega %.1f rpm (cmd %.1f), torque %.0f %%, try %d",
                      out.cause, in.screw_omega_rpm, in.omega_cmd_rpm, in.screw_torque_percent, out.tries);
        events_.push_back({t, "screw", "jam_detected", text, daemon::alarm_code::kJamDetected, {}, {}});
        break;
      case control::JamEvent::kCleared:
        std::snprintf(text, sizeof text, "jam cleared; feeding resumes at most %.1f rpm", out.omega_cap_rpm);
        events_.push_back({t, "screw", "jam_cleared", text, daemon::alarm_code::kJamCleared, {}, {}});
        break;
      case control::JamEvent::kLockedOut:
        std::snprintf(text, sizeof text, "jam not cleared (%s), try %d: locked out", out.cause, out.tries);
        events_.push_back({t, "screw", "jam_locked_out", text, daemon::alarm_code::kJamLockedOut, {}, {}});
        break;
      case control::JamEvent::kOperatorCleared:
      case control::JamEvent::kNone: break;
    }
    return;
  }
  ReplayDrive* drive = d.drive(node);
  if (drive == nullptr) {
    ++summary_.other;
    return;
  }
  const canopen::TimePoint now = time_point(t);
  switch (function) {
    case canopen::kHeartbeatBase:
      if (const auto hb = canopen::decode_heartbeat(f)) {
        drive->last_heartbeat_ns = t;
        if (drive->heartbeat_lost) {
          drive->heartbeat_lost = false;
          drive->report("heartbeat_regained", "heartbeat is back", daemon::alarm_code::kHeartbeatRegained);
        }
        if (!drive->nmt || *drive->nmt != hb->state || hb->state == canopen::NmtState::kBootUp) {
          const std::string from = drive->nmt ? canopen::to_string(*drive->nmt) : "unknown";
          drive->report("nmt_state", "NMT " + from + " -> " + canopen::to_string(hb->state), 0, from,
                        canopen::to_string(hb->state));
          drive->nmt = hb->state;
        }
        return;
      }
      break;
    case canopen::kEmcyBase:
      if (const auto emcy = canopen::decode_emcy(f)) {
        ++summary_.emcys;
        const asda_a2::Alarm* a = asda_a2::find_alarm(emcy->emcy.code);
        if (a != nullptr && a->jam_signature) drive->overload_emcy = true;
        if (emcy->emcy.code == 0) drive->overload_emcy = false;
        drive->report("emcy",
                      "EMCY " + hex4(emcy->emcy.code) + " " +
                          (emcy->emcy.code == 0 ? std::string("error reset")
                           : a != nullptr       ? std::string(a->id) + " " + a->name
                                                : canopen::emcy_class_text(emcy->emcy.code)),
                      emcy->emcy.code);
        return;
      }
      break;
    default: break;
  }
  if (function == canopen::kRpdoBase[0]) {
    drive->take_rpdo1(f);
    return;
  }
  for (std::uint8_t number = 1; number <= 4; ++number) {
    if (function != canopen::kTpdoBase[number - 1]) continue;
    ++summary_.tpdos;
    drive->on_tpdo(number, f, now);
    return;
  }
  ++summary_.other;
}

}  // namespace afsd::replay
