// JSON for afsd-monitor --json: one object per sample, the sample's fields under their IDL names,
// enums as their lower-case names (see dds/samples.hpp), plus "topic".
#pragma once

#include <nlohmann/json.hpp>

#include "idl/alarm.h"
#include "idl/command.h"
#include "idl/dem.h"
#include "idl/drive.h"
#include "idl/feeder.h"
#include "idl/health.h"

namespace afsd::tools {

nlohmann::json to_json(const msg::DriveState& s);
nlohmann::json to_json(const msg::DriveIdentity& s);
nlohmann::json to_json(const msg::FeederSetpoint& s);
nlohmann::json to_json(const msg::FeederPrediction& s);
nlohmann::json to_json(const msg::DemResult& s);
nlohmann::json to_json(const msg::Alarm& s);
nlohmann::json to_json(const msg::LoopHealth& s);
nlohmann::json to_json(const msg::FeederConfiguration& s);
nlohmann::json to_json(const msg::FeederCommand& s);
nlohmann::json to_json(const msg::CommandReply& s);

}  // namespace afsd::tools
