// Google Benchmark micro-benchmarks of the DEM engine: the contact law alone, and whole steps of a
// small settled bed (the full-size comparison with LIGGGHTS is bench/dem-vs-liggghts.sh).
#include <benchmark/benchmark.h>

#include <vector>

#include "models/dem/contact.hpp"
#include "models/dem/engine.hpp"
#include "models/dem/insertion.hpp"

namespace {

using namespace afsd::dem;

void BM_ContactLaw(benchmark::State& state) {
  const PairCoefficients c = pair_coefficients(table2_material(), table2_material());
  std::vector<ContactHistory> history(1024);
  ContactInput in{};
  in.normal = {0.0, 0.6, 0.8};
  in.r_eff_m = 0.2275e-3;
  in.sqrt_m_eff = 7.3e-4;
  in.sqrt_rolling_inertia = 1.0e-8;
  in.v_rel_m_s = {1e-3, 2e-4, -1e-4};
  in.w_rel_rad_s = {0.1, 0.2, 0.3};
  in.dt_s = 1e-6;
  std::size_t k = 0;
  for (auto _ : state) {
    in.overlap_m = 1e-6 + static_cast<double>(k & 7) * 1e-8;
    benchmark::DoNotOptimize(hertz_mindlin_epsd(in, c, history[k & 1023]));
    ++k;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_ContactLaw);

// 2000 spheres of 0.91 mm poured into a 10 mm tube and settled once; then timed steps.
void BM_SettledBedStep(benchmark::State& state) {
  EngineConfig cfg;
  cfg.dt_s = 1e-6;
  cfg.min_particle_radius_m = 0.455e-3;
  cfg.skin_m = 0.2e-3;
  cfg.threads = static_cast<int>(state.range(0));
  Engine e(cfg);
  e.add_wall(Wall("floor", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
  e.add_wall(Wall("tube", CylinderGeometry{{0, 0, 0}, {0, 0, 1}, 5e-3}));
  Rng rng(1);
  InsertRequest req;
  req.count = 2000;
  insert_random(e, CylinderRegion{{0, 0, 0.5e-3}, {0, 0, 1}, 4.5e-3, 40e-3}, SizeDistribution::mono(0.91e-3), req, rng);
  e.run(80000);
  for (auto _ : state) e.run(100);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 100 * static_cast<std::int64_t>(e.size()));
  state.counters["contacts_per_particle"] = e.mean_coordination();
}
BENCHMARK(BM_SettledBedStep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
