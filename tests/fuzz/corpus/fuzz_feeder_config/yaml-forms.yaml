# YAML forms a config may meet: anchors and aliases, flow collections, quoted and tagged scalars,
# a key twice, explicit documents.
---
rig: &rig {funnel_inner_diameter_mm: 20.0, blade_diameter_mm: !!float 16, shaft_diameter_mm: "8.0"}
control:
  jam_margin_fraction: 0.2
  jam_margin_fraction: 0.5
  omega_max_rpm: 1.2e2
  loop_rate_hz: .inf
copy: *rig
list: [1, 2, {a: b}]
? complex key
: value
...
