# Poured bed of powder A (ten size classes, Table 2 material) in a 20 mm tube: the packing-fraction
# validation of bench/dem-packing-validation.sh. Run: afsd-dem run bench/dem-cases/poured-bed-powder-a.yaml
duration_s: 0.35
engine:
  rayleigh_fraction: 0.2
  skin_mm: 0.2
particles:
  sizes: powder_a
  insert:
    base_center_mm: "0 0 1"
    axis: "0 0 1"
    radius_mm: 9.3
    height_mm: 57
    count: 10000
    seed: 32452867
walls:
  floor:
    type: plane
    point_mm: "0 0 0"
    normal: "0 0 1"
  tube:
    type: cylinder
    point_mm: "0 0 0"
    axis: "0 0 1"
    radius_mm: 10
probes:
  core:
    base_center_mm: "0 0 2"
    axis: "0 0 1"
    radius_mm: 8
    height_mm: 14
output:
  directory: out/poured-bed-powder-a
  vtk_every_s: 0.05
  csv_every_s: 0.01
  checkpoint: true
