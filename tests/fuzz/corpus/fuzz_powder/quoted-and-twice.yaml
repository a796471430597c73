name: X
material: 'test powder'
density_kg_m3: "2700"
d10_mm: 0.82
d50_mm: 0.91
d50_mm: 0.95
d90_mm: 1.02
rf_crit: !!str 5.0
rf_crit_confidence_percent: 94.3
mfr_model: {phi_gap: 0.55, phi_screw_eta: 0.243, knee_smoothing: 0.3}
