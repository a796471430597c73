// CPU cost of one CANopen master cycle for the rig's two drives, as the daemon's loop runs it:
// poll() takes and decodes the four TPDOs (two per drive) and runs the timers, the targets are set,
// sync_and_write() sends the two RPDOs and the SYNC. Baseline, on the same bus with the same
// endpoints: the bare in-process bus moving the same seven frames (four in, three out) without the
// master. Their ratio is the master's own cost in units of "moving the frames", which holds on a
// noisy machine where absolute times do not (bench/run-can-bench.sh prints the medians). The same
// cycle with the flight recorder attached (daemon/recorder/flight_recorder.hpp: the frame tap on
// all seven frames plus one loop sample) gives the recorder's cost in the loop.
#include <benchmark/benchmark.h>

#include <array>
#include <memory>
#include <vector>

#include <unistd.h>

#include <filesystem>

#include "daemon/recorder/flight_recorder.hpp"
#include "daemon/recorder/time_text.hpp"
#include "drivers/asda_a2/asda_a2.hpp"
#include "drivers/can/in_process_bus.hpp"
#include "drivers/canopen/master.hpp"
#include "drivers/sim/sim_rig.hpp"

namespace {

using namespace afsd;
using namespace std::chrono_literals;

// Two drives booted and enabled against the simulated rig in simulated time; then the simulator
// stops and an injector endpoint replays the TPDOs the drives sent in their last cycle.
struct Rig {
  Rig()
      : master_bus(bus.open()),
        screw_bus(bus.open()),
        traverse_bus(bus.open()),
        injector(bus.open()),
        model(feeder::ScrewGeometry{}, feeder::PowderPhysics{2700.0, 0.91, 5.0}, feeder::MfrCoefficients{}),
        sim(*screw_bus, *traverse_bus, sim::RigConfig{}, model),
        master(*master_bus, canopen::MasterConfig{}),
        screw(1, asda_a2::Profile{}),
        traverse(2, traverse_profile()) {
    master.add_driver(screw);
    master.add_driver(traverse);
    master.boot(now);
    screw.enable();
    traverse.enable();
    for (int i = 0; i < 2000 && !(screw.state() == ds402::State::kOperationEnabled &&
                                  traverse.state() == ds402::State::kOperationEnabled);
         ++i) {
      cycle_with_sim();
    }
    if (screw.state() != ds402::State::kOperationEnabled) throw std::runtime_error("bench rig did not enable");
    // Capture one cycle's TPDOs as the injector hears them, then stop the simulator for good.
    can::Frame f;
    while (injector->receive(f)) {}
    cycle_with_sim();
    while (injector->receive(f)) {
      if ((f.id & 0x780) == 0x180 || (f.id & 0x780) == 0x280) tpdos.push_back(f);
    }
    if (tpdos.size() != 4) throw std::runtime_error("expected 4 TPDOs per cycle");
    master.poll(now);  // the master takes that cycle's TPDOs too, so the measured loop starts empty
  }
  static asda_a2::Profile traverse_profile() {
    asda_a2::Profile p;
    p.lead_mm_per_rev = 5.0;
    return p;
  }
  void cycle_with_sim() {
    master.poll(now);
    master.sync_and_write(now);
    sim.step(now);
    now += 2ms;
  }

  can::InProcessBus bus;
  std::unique_ptr<can::CanBus> master_bus, screw_bus, traverse_bus, injector;
  feeder::FeederModel model;
  sim::SimRig sim;
  canopen::Master master;
  asda_a2::AsdaA2Drive screw, traverse;
  canopen::TimePoint now{std::chrono::seconds(1000)};
  std::vector<can::Frame> tpdos;
};

// The loop's master cycle; with `flight`, recorded as the daemon records it.
void master_cycles(benchmark::State& state, recorder::FlightRecorder* flight) {
  Rig rig;
  if (flight != nullptr) rig.master.add_frame_observer(*flight);
  recorder::LoopSampleRecord sample;
  can::Frame f;
  double rpm = 0.0;
  benchmark::IterationCount syncs = 0;
  const std::uint64_t updates_before = rig.screw.feedback().updates + rig.traverse.feedback().updates;
  for (auto _ : state) {
    for (const can::Frame& t : rig.tpdos) rig.injector->send(t);
    rig.master.poll(rig.now);
    rpm = rig.screw.actual_output_rpm() + rig.traverse.actual_speed_mm_s();
    rig.screw.set_target_output_rpm(30.0);
    rig.traverse.set_target_speed_mm_s(10.0);
    syncs += rig.master.sync_and_write(rig.now) ? 1 : 0;
    if (flight != nullptr) {
      sample.time_unix_ns = recorder::realtime_ns();
      sample.omega_rpm = rpm;
      flight->record(sample);
    }
    while (rig.injector->receive(f)) benchmark::DoNotOptimize(f);
    rig.now += 2ms;
  }
  benchmark::DoNotOptimize(rpm);
  if (syncs != state.iterations()) state.SkipWithError("a cycle sent no SYNC");
  const std::uint64_t decoded = rig.screw.feedback().updates + rig.traverse.feedback().updates - updates_before;
  if (decoded != 4u * static_cast<std::uint64_t>(state.iterations()))
    state.SkipWithError(
        ("not every TPDO was decoded: " + std::to_string(decoded) + " of 4 x " + std::to_string(state.iterations()))
            .c_str());
}
void BM_MasterCycleTwoDrives(benchmark::State& state) { master_cycles(state, nullptr); }
BENCHMARK(BM_MasterCycleTwoDrives);

void BM_MasterCycleTwoDrivesRecorded(benchmark::State& state) {
  recorder::FlightRecorderSettings settings;  // the shipped window at 500 Hz; nothing is written
  settings.state_dir = std::filesystem::temp_directory_path() / ("afsd-bench-recorder-" + std::to_string(::getpid()));
  {
    recorder::FlightRecorder flight(settings);
    master_cycles(state, &flight);
  }
  std::filesystem::remove_all(settings.state_dir);
}
BENCHMARK(BM_MasterCycleTwoDrivesRecorded);

void BM_BaselineBareBusSameFrames(benchmark::State& state) {
  Rig rig;
  std::array<can::Frame, 3> out{};  // two RPDOs and the SYNC, as the master sends them
  rig.screw.write_rpdos(std::span<can::Frame>(out.data(), 1));
  rig.traverse.write_rpdos(std::span<can::Frame>(out.data() + 1, 1));
  out[2] = canopen::encode_sync();
  can::Frame f;
  for (auto _ : state) {
    for (const can::Frame& t : rig.tpdos) rig.injector->send(t);
    while (rig.master_bus->receive(f)) benchmark::DoNotOptimize(f);
    for (const can::Frame& o : out) rig.master_bus->send(o);
    while (rig.injector->receive(f)) benchmark::DoNotOptimize(f);
  }
}
BENCHMARK(BM_BaselineBareBusSameFrames);

}  // namespace

BENCHMARK_MAIN();
