// Cost of one full evaluation of the reduced-order model (RF, omega_jam, knee, MFR, NMFR, verdict),
// as the real-time loop runs it every cycle, against a baseline the loop also pays every cycle: one
// clock_gettime(CLOCK_MONOTONIC). Run both in one process and compare (bench/run-model-bench.sh).
#include <benchmark/benchmark.h>

#include <time.h>

#include <array>

#include "models/feeder/feeder_model.hpp"

namespace {

using afsd::feeder::FeederModel;
using afsd::feeder::OperatingPoint;

// Operating points spread over the paper's range so branch prediction and constant folding cannot
// turn the evaluation into a replay.
std::array<OperatingPoint, 64> operating_points() {
  std::array<OperatingPoint, 64> points{};
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i] = {1.0 + 0.3 * static_cast<double>(i), 10.0 + 1.7 * static_cast<double>(i),
                 1.5 + 0.03 * static_cast<double>(i)};
  }
  return points;
}

void BM_FeederModelEvaluate(benchmark::State& state) {
  const FeederModel model({}, {2700.0, 0.91, 5.0}, {0.55, 0.243, 0.3});
  const auto points = operating_points();
  std::size_t i = 0;
  for (auto _ : state) {
    auto e = model.evaluate(points[i++ & 63u]);
    benchmark::DoNotOptimize(e);
  }
}
BENCHMARK(BM_FeederModelEvaluate);

// The loop evaluates the measured and the commanded state each cycle.
void BM_FeederModelEvaluateMeasuredAndCommanded(benchmark::State& state) {
  const FeederModel model({}, {2700.0, 0.91, 5.0}, {0.55, 0.243, 0.3});
  const auto points = operating_points();
  std::size_t i = 0;
  for (auto _ : state) {
    auto measured = model.evaluate(points[i & 63u]);
    auto commanded = model.evaluate(points[(i + 7) & 63u]);
    ++i;
    benchmark::DoNotOptimize(measured);
    benchmark::DoNotOptimize(commanded);
  }
}
BENCHMARK(BM_FeederModelEvaluateMeasuredAndCommanded);

void BM_BaselineClockGettime(benchmark::State& state) {
  timespec now{};
  for (auto _ : state) {
    clock_gettime(CLOCK_MONOTONIC, &now);
    benchmark::DoNotOptimize(now);
  }
}
BENCHMARK(BM_BaselineClockGettime);

}  // namespace

BENCHMARK_MAIN();
