duration_s: 0.01
engine:
  dt_s: 1e-6
  skin_mm: 0.1
material:
  density_kg_m3: 2700
  friction: 0.4
particles:
  sizes: mono
  diameter_mm: 0.9
  insert:
    base_center_mm: "0 0 1"
    axis: "0 0 1"
    radius_mm: 3
    height_mm: 4
    count: 20
    seed: 7
walls:
  floor:
    type: plane
    point_mm: "0 0 0"
    normal: "0 0 1"
  tube:
    type: cylinder
    point_mm: "0 0 0"
    axis: "0 0 1"
    radius_mm: 4
    axial_min_mm: -1
    axial_max_mm: 10
  plate:
    type: stl
    file: plate.stl
    unit_m: 0.001
    motion:
      rpm: 30
      center_mm: "0 0 0"
      axis: "0 0 1"
      velocity_mm_s: "0 0 -1"
      surface_velocity_mm_s: "1 0 0"
probes:
  core:
    base_center_mm: "0 0 0.5"
    axis: "0 0 1"
    radius_mm: 2
    height_mm: 2
output:
  directory: out/fuzz-case
  vtk_every_s: 0
  csv_every_s: 0.001
  checkpoint: false
