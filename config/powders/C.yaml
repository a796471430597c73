# Powder C: 7075 aluminium alloy, near-spherical fine particles (Nan et al., Table 1, Table 4).
name: C
material: 7075 aluminium alloy
density_kg_m3: 2810
d10_mm: 0.031
d50_mm: 0.098
d90_mm: 0.21
rf_crit: 8.8                       # Table 4
rf_crit_confidence_percent: 93.7
mfr_model:
  # Defaults shared by all powders, set so the knee matches powder B's (section 3.2.1).
  phi_gap: 0.55
  phi_screw_eta: 0.243
  knee_smoothing: 0.3
