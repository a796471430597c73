// The DDS command path of the daemon: a FeederCommand sample as it arrives on the wire (CDR bytes,
// deserialized by the type its reader registers), converted (dds/convert.hpp) and judged by apply_command()
// (daemon/commands.hpp) against the loop parameters of the shipped config. Checks what that
// validator promises: a rejected command names a field and a reason and changes nothing, and no
// sequence of accepted commands leaves a setting outside its allowed range.
//
// Input: one byte of loop state (bit 0 running, 1 safe-stopped, 2 fault present, 3 jam lock-out),
// then commands, each a length byte and that many bytes of CDR payload (with its encapsulation).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "config/feeder_config.hpp"
#include "daemon/commands.hpp"
#include "dds/convert.hpp"
#include "dds/topics.hpp"
#include "idl/commandPubSubTypes.h"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace afsd;

const daemon::LoopParameters& parameters() {
  static const daemon::LoopParameters p = daemon::make_loop_parameters(
      config::load_feeder_config(std::filesystem::path(AFSD_SOURCE_DIR) / "config" / "afsd-feeder.yaml"), 1);
  return p;
}

void require(bool ok) {
  if (!ok) std::abort();
}

bool same(const daemon::OperatorSettings& a, const daemon::OperatorSettings& b) {
  return a.request.enabled == b.request.enabled && a.request.mfr_mode == b.request.mfr_mode &&
         std::memcmp(&a.request.omega_rpm, &b.request.omega_rpm, sizeof(double)) == 0 &&
         std::memcmp(&a.request.mfr_g_s, &b.request.mfr_g_s, sizeof(double)) == 0 &&
         std::memcmp(&a.request.u_mm_s, &b.request.u_mm_s, sizeof(double)) == 0 &&
         std::memcmp(&a.gap_mm, &b.gap_mm, sizeof(double)) == 0 && a.powder_index == b.powder_index;
}

void check_settings(const daemon::OperatorSettings& s, const daemon::LoopParameters& p) {
  require(s.powder_index < p.powder_count);
  require(s.request.omega_rpm >= 0.0 && s.request.omega_rpm <= p.limits.omega_max_rpm);
  require(s.request.mfr_g_s >= 0.0 && s.request.mfr_g_s <= p.mfr_max_g_s);
  require(s.request.u_mm_s >= 0.0 && s.request.u_mm_s <= p.limits.u_max_mm_s);
  require(s.gap_mm > p.powders[s.powder_index].physics.particle_size_mm && s.gap_mm <= 50.0);
}

std::vector<std::uint8_t> serialized(const msg::FeederCommand& command) {
  msg::FeederCommandPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  msg::FeederCommand copy = command;
  if (!type.serialize(&copy, &payload)) std::abort();
  return {payload.data, payload.data + payload.length};
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::write_seeds_if_asked([] {
    std::vector<fuzz::Seed> seeds;
    auto seed = [&](const char* name, std::uint8_t state, std::initializer_list<msg::FeederCommand> commands) {
      std::vector<std::uint8_t> bytes{state};
      for (const auto& c : commands) {
        const auto payload = serialized(c);
        bytes.push_back(static_cast<std::uint8_t>(payload.size()));
        bytes.insert(bytes.end(), payload.begin(), payload.end());
      }
      seeds.push_back({name, bytes});
    };
    msg::FeederCommand enable;
    enable.command_id(1);
    enable.sender("afsd-cmd@rig:1");
    enable.kind(msg::COMMAND_ENABLE);
    msg::FeederCommand set = enable;
    set.command_id(2);
    set.kind(msg::COMMAND_SET);
    set.target_mode(msg::TARGET_OMEGA);
    set.omega_target_rpm(50.0);
    set.u_target_given(true);
    set.u_target_mm_s(10.0);
    msg::FeederCommand mfr = set;
    mfr.target_mode(msg::TARGET_MFR);
    mfr.mfr_target_g_s(0.5);
    msg::FeederCommand disable = enable;
    disable.kind(msg::COMMAND_DISABLE);
    msg::FeederCommand gap = enable;
    gap.kind(msg::COMMAND_SET_GAP);
    gap.gap_mm(4.0);
    msg::FeederCommand powder = enable;
    powder.kind(msg::COMMAND_SET_POWDER);
    powder.powder_name("B");
    msg::FeederCommand ack = enable;
    ack.kind(msg::COMMAND_ACK_ALARM);
    ack.alarm_code(0xA016);
    msg::FeederCommand clear = enable;
    clear.kind(msg::COMMAND_CLEAR_JAM);
    seed("run-and-set", 0x01, {enable, set, mfr, disable});
    seed("gap-and-powder", 0x01, {gap, powder, enable});
    seed("after-safe-stop", 0x0E, {ack, clear, enable});
    return seeds;
  });
  (void)parameters();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const daemon::LoopParameters& p = parameters();
  daemon::CommandContext context;
  context.running = data[0] & 1;
  context.safe_stopped = data[0] & 2;
  context.fault_present = data[0] & 4;
  context.jam_locked_out = data[0] & 8;
  daemon::OperatorSettings settings;
  // The type the daemon's reader registers (dds/topics.hpp).
  afsd::dds::CheckedType<msg::FeederCommandPubSubType> type;
  for (std::size_t at = 1; at < size;) {
    const std::size_t length = data[at++];
    if (at + length > size) break;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(length));
    if (length > 0) std::memcpy(payload.data, data + at, length);
    payload.length = static_cast<std::uint32_t>(length);
    at += length;
    msg::FeederCommand wire;
    if (!type.deserialize(&payload, &wire)) continue;  // the reader drops what does not deserialize
    const afsd::dds::CommandSample command = afsd::dds::from_idl(wire);
    const daemon::OperatorSettings before = settings;
    const daemon::CommandOutcome outcome = daemon::apply_command(command, p, context, settings);
    if (!outcome.accepted) {
      require(same(before, settings));
      require(outcome.field.view().size() > 0 && outcome.reason.view().size() > 0);
    }
    check_settings(settings, p);
  }
  return 0;
}
