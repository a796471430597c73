// The driver-side settings taken from the loaded configuration (config/feeder_config.hpp), so the
// daemon, afsd-sim-drive and the tests read the same keys the same way.
#pragma once

#include "config/feeder_config.hpp"
#include "drivers/asda_a2/asda_a2.hpp"
#include "drivers/can/socketcan_bus.hpp"
#include "drivers/canopen/master.hpp"
#include "drivers/sim/sim_rig.hpp"

namespace afsd::drivers {

can::SocketCanOptions socketcan_options(const config::FeederConfig& c);
canopen::MasterConfig master_config(const config::FeederConfig& c);
asda_a2::Profile screw_profile(const config::FeederConfig& c);
asda_a2::Profile traverse_profile(const config::FeederConfig& c);
// Both simulated drives with the node IDs, units and gear of the configured ones.
sim::RigConfig rig_config(const config::FeederConfig& c);

}  // namespace afsd::drivers
