# Powder B: polyethylene, irregular particles (Nan et al., Table 1, Table 4).
name: B
material: polyethylene
density_kg_m3: 950
d10_mm: 1.04
d50_mm: 1.25
d90_mm: 1.59
rf_crit: 15.1                      # Table 4
rf_crit_confidence_percent: 92.0
mfr_model:
  # Chosen to match the knees of section 3.2.1 at gap 3 mm: omega_c 30 rpm at U 10 mm/s, 60 rpm at
  # 20 mm/s. phi_gap / phi_screw_eta = omega_c pi/4 (D_i^2 - D_s^2) L_eff / (60 U (delta - d_p) D_i).
  phi_gap: 0.55
  phi_screw_eta: 0.243
  knee_smoothing: 0.3
