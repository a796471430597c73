// Plain samples <-> fastddsgen types. Used by the bridge's publisher thread (not the loop).
#pragma once

#include "dds/samples.hpp"
#include "idl/alarm.h"
#include "idl/command.h"
#include "idl/dem.h"
#include "idl/drive.h"
#include "idl/feeder.h"
#include "idl/health.h"

namespace afsd::dds {

void to_idl(const DriveStateSample& in, msg::DriveState& out);
void to_idl(const DriveIdentitySample& in, msg::DriveIdentity& out);
void to_idl(const SetpointSample& in, msg::FeederSetpoint& out);
void to_idl(const PredictionSample& in, msg::FeederPrediction& out);
void to_idl(const DemResultSample& in, msg::DemResult& out);
void to_idl(const AlarmSample& in, msg::Alarm& out);
// dds_dropped_samples is the bridge's count, not the loop's.
void to_idl(const LoopHealthSample& in, std::uint64_t dds_dropped_samples, msg::LoopHealth& out);
void to_idl(const ConfigurationSample& in, msg::FeederConfiguration& out);
void to_idl(const CommandReplySample& in, msg::CommandReply& out);

CommandSample from_idl(const msg::FeederCommand& in) noexcept;

}  // namespace afsd::dds
