#include "daemon/dds/dds_bridge.hpp"

#include <pthread.h>
#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <functional>
#include <optional>
#include <sstream>
#include <type_traits>

#include "daemon/dds/decimator.hpp"
#include "daemon/dds/shm_cleaner.hpp"
#include "dds/convert.hpp"
#include "dds/topics.hpp"
#include "idl/alarmPubSubTypes.h"
#include "idl/commandPubSubTypes.h"
#include "idl/demPubSubTypes.h"
#include "idl/drivePubSubTypes.h"
#include "idl/feederPubSubTypes.h"
#include "idl/healthPubSubTypes.h"

namespace afsd::dds {

namespace fdds = eprosima::fastdds::dds;

namespace {

// Longest the publisher sleeps, so alarms and replies leave within 10 ms even at low telemetry rates.
constexpr std::int64_t kMaxServicePeriodNs = 10'000'000;
// Distinct drives the bridge keeps a newest sample for (the rig has two).
constexpr std::size_t kMaxDrives = 8;

std::int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

template <typename Sample>
void stamp(Sample& s) {
  if (s.time_unix_ns == 0) s.time_unix_ns = now_unix_ns();
}

// Runs on Fast DDS's listener thread, the single producer of the command queue.
class CommandListener : public fdds::DataReaderListener {
 public:
  using Deliver = std::function<void(const msg::FeederCommand&, const fdds::SampleInfo&)>;
  explicit CommandListener(Deliver deliver) : deliver_(std::move(deliver)) {}

  void on_data_available(fdds::DataReader* reader) override {
    msg::FeederCommand command;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) deliver_(command, info);
    }
  }

 private:
  Deliver deliver_;
};

}  // namespace

struct DdsBridge::Impl {
  // Declared before the participant: the participant (and the reader using it) goes first.
  std::unique_ptr<CommandListener> command_listener;
  std::unique_ptr<Participant> participant;
  fdds::DataWriter* drive_writer = nullptr;
  fdds::DataWriter* identity_writer = nullptr;
  fdds::DataWriter* setpoint_writer = nullptr;
  fdds::DataWriter* prediction_writer = nullptr;
  fdds::DataWriter* dem_writer = nullptr;
  fdds::DataWriter* alarm_writer = nullptr;
  fdds::DataWriter* health_writer = nullptr;
  fdds::DataWriter* configuration_writer = nullptr;
  fdds::DataWriter* reply_writer = nullptr;
  fdds::DataReader* command_reader = nullptr;

  // Publisher-thread state: newest unpublished telemetry and the rate gates.
  std::array<std::optional<DriveStateSample>, kMaxDrives> drives{};
  std::optional<SetpointSample> setpoint;
  std::optional<PredictionSample> prediction;
  std::optional<LoopHealthSample> health;
  Decimator telemetry_gate{50.0};
  Decimator health_gate{2.0};
  std::int64_t service_period_ns = kMaxServicePeriodNs;
};

ConfigurationSample make_configuration_sample(const config::FeederConfig& c) {
  ConfigurationSample s;
  s.config_file.set(c.source_file);
  s.powder_name.set(c.powder.name);
  s.powder_density_kg_m3 = c.powder.physics.density_kg_m3;
  s.powder_d50_mm = c.powder.physics.particle_size_mm;
  s.rf_crit = c.powder.physics.rf_crit;
  s.funnel_inner_diameter_mm = c.geometry.funnel_inner_diameter_mm;
  s.blade_diameter_mm = c.geometry.blade_diameter_mm;
  s.shaft_diameter_mm = c.geometry.shaft_diameter_mm;
  s.pitch_mm = c.geometry.pitch_mm;
  s.blade_thickness_mm = c.geometry.blade_thickness_mm;
  s.gap_mm = c.gap_mm;
  s.jam_margin_fraction = c.control.jam_margin_fraction;
  s.omega_max_rpm = c.control.omega_max_rpm;
  s.u_max_mm_s = c.control.u_max_mm_s;
  s.omega_ramp_rpm_s = c.control.omega_ramp_rpm_s;
  s.loop_rate_hz = c.control.loop_rate_hz;
  s.telemetry_rate_hz = c.dds.telemetry_rate_hz;
  s.can_interface.set(c.can.interface);
  s.screw_node_id = static_cast<std::uint16_t>(c.screw_drive.node_id);
  s.traverse_node_id = static_cast<std::uint16_t>(c.traverse_drive.node_id);
  return s;
}

DdsBridge::DdsBridge(const config::DdsConfig& config, const std::string& participant_name)
    : config_(config), impl_(std::make_unique<Impl>()) {
  if (config_.clean_shm_on_start) {
    const ShmCleanResult cleaned = clean_stale_shm_files();
    if (cleaned.stale_segments_removed + cleaned.stale_ports_removed > 0) {
      spdlog::info("dds: removed {} stale shared-memory segments and {} ports from /dev/shm",
                   cleaned.stale_segments_removed, cleaned.stale_ports_removed);
    }
  }
  Impl& d = *impl_;
  d.telemetry_gate = Decimator(config_.telemetry_rate_hz);
  d.health_gate = Decimator(config_.health_rate_hz);
  d.service_period_ns = std::min(d.telemetry_gate.period_ns(), kMaxServicePeriodNs);

  d.participant = std::make_unique<Participant>(config_.domain_id, config_.profile_file, participant_name,
                                                config_.ros2_naming ? Naming::kRos2 : Naming::kAfsd);
  Participant& p = *d.participant;
  d.drive_writer = p.make_writer<msg::DriveStatePubSubType>(kDriveStateTopic, TopicQos::kTelemetry);
  d.identity_writer = p.make_writer<msg::DriveIdentityPubSubType>(kDriveIdentityTopic, TopicQos::kState);
  d.setpoint_writer = p.make_writer<msg::FeederSetpointPubSubType>(kSetpointTopic, TopicQos::kTelemetry);
  d.prediction_writer = p.make_writer<msg::FeederPredictionPubSubType>(kPredictionTopic, TopicQos::kTelemetry);
  d.dem_writer = p.make_writer<msg::DemResultPubSubType>(kDemResultTopic, TopicQos::kState);
  d.alarm_writer = p.make_writer<msg::AlarmPubSubType>(kAlarmTopic, TopicQos::kAlarm);
  d.health_writer = p.make_writer<msg::LoopHealthPubSubType>(kLoopHealthTopic, TopicQos::kState);
  d.configuration_writer = p.make_writer<msg::FeederConfigurationPubSubType>(kConfigurationTopic, TopicQos::kState);
  d.reply_writer = p.make_writer<msg::CommandReplyPubSubType>(kCommandReplyTopic, TopicQos::kReply);

  d.command_listener =
      std::make_unique<CommandListener>([this](const msg::FeederCommand& command, const fdds::SampleInfo& info) {
        commands_received_.fetch_add(1, std::memory_order_relaxed);
        CommandSample sample = from_idl(command);
        std::ostringstream guid;
        guid << info.sample_identity.writer_guid();
        sample.sender_guid.set(guid.str());
        if (command_queue_.try_push(sample)) return;
        // The loop is not draining: refuse here rather than lose the command silently.
        commands_dropped_.fetch_add(1, std::memory_order_relaxed);
        msg::CommandReply reply;
        CommandReplySample busy = make_reply(sample, false, "command_id", "daemon busy: command queue full");
        busy.time_unix_ns = now_unix_ns();
        to_idl(busy, reply);
        impl_->reply_writer->write(&reply);
      });
  d.command_reader =
      p.make_reader<msg::FeederCommandPubSubType>(kCommandTopic, TopicQos::kCommand, d.command_listener.get());

  publisher_ = std::thread([this] { run_publisher(); });
}

DdsBridge::~DdsBridge() {
  {
    std::lock_guard<std::mutex> lock(stop_mutex_);
    stop_ = true;
  }
  stop_cv_.notify_all();
  publisher_.join();
  // The participant goes first, while everything its listener thread touches (impl_->reply_writer,
  // command_queue_) still exists.
  impl_->participant.reset();
}

void DdsBridge::count_drop(bool pushed) noexcept {
  if (!pushed) dropped_samples_.fetch_add(1, std::memory_order_relaxed);
}

bool DdsBridge::push_drive_state(const DriveStateSample& s) noexcept {
  const bool ok = drive_queue_.try_push(s);
  count_drop(ok);
  return ok;
}
bool DdsBridge::push_drive_identity(const DriveIdentitySample& s) noexcept {
  const bool ok = identity_queue_.try_push(s);
  count_drop(ok);
  return ok;
}
bool DdsBridge::push_setpoint(const SetpointSample& s) noexcept {
  const bool ok = setpoint_queue_.try_push(s);
  count_drop(ok);
  return ok;
}
bool DdsBridge::push_prediction(const PredictionSample& s) noexcept {
  const bool ok = prediction_queue_.try_push(s);
  count_drop(ok);
  return ok;
}
bool DdsBridge::push_alarm(const AlarmSample& s) noexcept {
  const bool ok = alarm_queue_.try_push(s);
  count_drop(ok);
  return ok;
}
bool DdsBridge::push_health(const LoopHealthSample& s) noexcept {
  const bool ok = health_queue_.try_push(s);
  count_drop(ok);
  return ok;
}
bool DdsBridge::push_reply(const CommandReplySample& s) noexcept {
  const bool ok = reply_queue_.try_push(s);
  count_drop(ok);
  return ok;
}
bool DdsBridge::push_dem_result(const DemResultSample& s) noexcept {
  const bool ok = dem_queue_.try_push(s);
  count_drop(ok);
  return ok;
}
bool DdsBridge::pop_command(CommandSample& out) noexcept { return command_queue_.try_pop(out); }

void DdsBridge::publish_configuration(const ConfigurationSample& sample) {
  ConfigurationSample s = sample;
  stamp(s);
  msg::FeederConfiguration out;
  to_idl(s, out);
  if (impl_->configuration_writer->write(&out)) published_samples_.fetch_add(1, std::memory_order_relaxed);
}

BridgeCounters DdsBridge::counters() const noexcept {
  return {dropped_samples_.load(std::memory_order_relaxed), commands_received_.load(std::memory_order_relaxed),
          commands_dropped_.load(std::memory_order_relaxed), published_samples_.load(std::memory_order_relaxed)};
}

void DdsBridge::run_publisher() {
  pthread_setname_np(pthread_self(), "afsd-dds-pub");  // for top -H and /proc/PID/task
  std::int64_t next_ns = monotonic_ns();
  for (;;) {
    bool stopping = false;
    {
      std::unique_lock<std::mutex> lock(stop_mutex_);
      const auto wake = std::chrono::steady_clock::time_point(std::chrono::nanoseconds(next_ns));
      stopping = stop_cv_.wait_until(lock, wake, [this] { return stop_; });
    }
    drain_and_publish(monotonic_ns(), stopping);
    if (stopping) return;
    next_ns += impl_->service_period_ns;
    // After a stall, restart the schedule instead of spinning through the missed wake-ups.
    const std::int64_t now = monotonic_ns();
    if (next_ns < now) next_ns = now;
  }
}

void DdsBridge::drain_and_publish(std::int64_t now_ns, bool flush) {
  Impl& d = *impl_;
  auto write = [this](fdds::DataWriter* writer, auto& idl_sample) {
    if (writer->write(&idl_sample)) published_samples_.fetch_add(1, std::memory_order_relaxed);
  };

  // Events: one for one, in order.
  auto publish_each = [&write]<typename Idl>(auto& queue, auto sample, fdds::DataWriter* writer,
                                             std::type_identity<Idl>) {
    while (queue.try_pop(sample)) {
      stamp(sample);
      Idl out;  // a fresh IDL sample each time, as the DDS reader sees it
      to_idl(sample, out);
      write(writer, out);
    }
  };
  publish_each(alarm_queue_, AlarmSample{}, d.alarm_writer, std::type_identity<msg::Alarm>{});
  publish_each(reply_queue_, CommandReplySample{}, d.reply_writer, std::type_identity<msg::CommandReply>{});
  publish_each(identity_queue_, DriveIdentitySample{}, d.identity_writer, std::type_identity<msg::DriveIdentity>{});
  publish_each(dem_queue_, DemResultSample{}, d.dem_writer, std::type_identity<msg::DemResult>{});

  // Telemetry and health: keep only the newest.
  DriveStateSample drive;
  while (drive_queue_.try_pop(drive)) {
    for (auto& slot : d.drives) {
      if (!slot || slot->node_id == drive.node_id) {
        slot = drive;
        break;
      }
    }
  }
  SetpointSample setpoint;
  while (setpoint_queue_.try_pop(setpoint)) d.setpoint = setpoint;
  PredictionSample prediction;
  while (prediction_queue_.try_pop(prediction)) d.prediction = prediction;
  LoopHealthSample health;
  while (health_queue_.try_pop(health)) d.health = health;

  if (d.telemetry_gate.due(now_ns) || flush) {
    for (auto& slot : d.drives) {
      if (!slot) continue;
      stamp(*slot);
      msg::DriveState out;
      to_idl(*slot, out);
      write(d.drive_writer, out);
      slot.reset();
    }
    if (d.setpoint) {
      stamp(*d.setpoint);
      msg::FeederSetpoint out;
      to_idl(*d.setpoint, out);
      write(d.setpoint_writer, out);
      d.setpoint.reset();
    }
    if (d.prediction) {
      stamp(*d.prediction);
      msg::FeederPrediction out;
      to_idl(*d.prediction, out);
      write(d.prediction_writer, out);
      d.prediction.reset();
    }
  }
  if (d.health && (d.health_gate.due(now_ns) || flush)) {
    stamp(*d.health);
    msg::LoopHealth out;
    to_idl(*d.health, dropped_samples_.load(std::memory_order_relaxed), out);
    write(d.health_writer, out);
    d.health.reset();
  }
}

}  // namespace afsd::dds
