# Powder A: pure aluminium cut from wire, near-cylindrical particles (Nan et al., Table 1, Table 4).
name: A
material: pure aluminium
density_kg_m3: 2700
d10_mm: 0.82
d50_mm: 0.91
d90_mm: 1.02
rf_crit: 5.0                       # Table 4
rf_crit_confidence_percent: 94.3   # section 3.1.3: 66 of 70 points on the right side
mfr_model:
  # Defaults shared by all powders, set so the knee matches powder B's (section 3.2.1); refine with
  # the DEM thread or measured data.
  phi_gap: 0.55
  phi_screw_eta: 0.243
  knee_smoothing: 0.3
