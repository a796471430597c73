// Ready-made cases: the settled-bed benchmark (the same case as bench/liggghts/in.settled-bed)
// and the rotating drum of section 2.2.3 used to calibrate mu_r.
#pragma once

#include <cstdint>
#include <memory>

#include "models/dem/engine.hpp"
#include "models/dem/insertion.hpp"

namespace afsd::dem {

// in.settled-bed: monodisperse 0.91 mm spheres, Table 2 material, dt 1 us, skin 0.2 mm, a plane at
// z = 0 inside a cylinder of radius 10 mm, insertion into r < 9.3 mm, 1 mm < z < 58 mm.
struct SettledBedCase {
  std::size_t particles = 10000;
  std::uint64_t seed = 32452867;
  int threads = 1;
};
std::unique_ptr<Engine> make_settled_bed(const SettledBedCase& c);
// The bed's packing fraction (Eq. 10) in a core cell away from the walls and the free surface:
// radius 8 mm, from z = 2 mm to 2 mm below the highest particle centre.
double settled_bed_packing_fraction(const Engine& e);

// Rotating drum, section 2.2.3: 80 mm diameter, 10 mm deep, 25 g of powder A, axis along y, gravity
// along -z, drum walls (shell and both end plates) turning at rpm.
struct DrumCase {
  double rpm = 10.0;
  double rolling_friction = 0.4;
  double mass_kg = 0.025;
  double diameter_m = 0.080;
  double depth_m = 0.010;
  // Multiplies Table 2's (already 1/100) Young's modulus; below 1 it buys a longer time step for
  // long validation runs, at the cost of larger (still small) overlaps.
  double stiffness_scale = 1.0;
  std::uint64_t seed = 1;
  int threads = 1;
};
std::unique_ptr<Engine> make_drum(const DrumCase& c);
// Starts the drum turning (the bed is poured and settled with the drum at rest).
void start_drum(Engine& e, const DrumCase& c);
// Slope of the bed's free surface in degrees: for a flat surface the bed is a circular segment whose
// centroid lies on the chord's perpendicular through the drum axis, so the slope equals the angle of
// the centroid direction from the vertical.
double drum_repose_angle_deg(const Engine& e);

}  // namespace afsd::dem
