// An ASD-A2 driver that records every event the master hands it, for tests to assert on.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "drivers/asda_a2/asda_a2.hpp"

namespace afsd::test {

class RecordingDrive : public asda_a2::AsdaA2Drive {
 public:
  using AsdaA2Drive::AsdaA2Drive;

  struct StateChange {
    ds402::State from, to;
  };
  struct TimedEmcy {
    canopen::Emcy emcy;
    canopen::TimePoint at;
  };

  std::optional<canopen::BootResult> boot;
  std::vector<StateChange> states;
  std::vector<std::uint16_t> error_codes;
  std::vector<TimedEmcy> emcys;
  std::vector<canopen::SdoResult> sdo_results;
  std::vector<std::string> sdo_data;
  std::vector<std::pair<can::BusState, can::BusState>> bus_states;
  std::vector<canopen::NmtState> nmt_states;
  std::optional<canopen::TimePoint> lost_last_seen, lost_at, regained_at;

  void on_boot(const canopen::BootResult& r) noexcept override { boot = r; }
  void on_nmt_state(canopen::NmtState s) noexcept override { nmt_states.push_back(s); }
  void on_heartbeat_lost(canopen::TimePoint last_seen, canopen::TimePoint now) noexcept override {
    lost_last_seen = last_seen;
    lost_at = now;
  }
  void on_heartbeat_regained(canopen::TimePoint now) noexcept override { regained_at = now; }
  void on_emcy(const canopen::Emcy& e, canopen::TimePoint now) noexcept override { emcys.push_back({e, now}); }
  void on_sdo_result(const canopen::SdoResult& r) noexcept override {
    sdo_results.push_back(r);
    sdo_data.emplace_back(reinterpret_cast<const char*>(r.data), r.size);
  }
  void on_bus_state(can::BusState previous, can::BusState current) noexcept override {
    bus_states.emplace_back(previous, current);
  }

 protected:
  void on_state_change(ds402::State from, ds402::State to, canopen::TimePoint) noexcept override {
    states.push_back({from, to});
  }
  void on_error_code(std::uint16_t, std::uint16_t current, canopen::TimePoint) noexcept override {
    error_codes.push_back(current);
  }
};

}  // namespace afsd::test
