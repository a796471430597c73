# afsd-feeder configuration. Every key carries its unit in its name; the daemon and the tools refuse
# to start on a file with unknown, missing, mistyped or out-of-range keys.

rig:
  # Funnel and screw of the paper's rig (Nan et al., section 2.1.1).
  funnel_inner_diameter_mm: 20.0   # D_i
  blade_diameter_mm: 16.0          # D_b, must not exceed D_i
  shaft_diameter_mm: 8.0           # D_s, must be below D_b
  pitch_mm: 8.0                    # p: ASSUMED, the paper does not give it; measure your screw
  blade_thickness_mm: 2.0          # t_s: ASSUMED, the paper does not give it; measure your screw
  gap_mm: 3.0                      # delta, funnel outlet to base; must exceed the powder's d50_mm

# Powder in use: a name looked up as powders/<name>.yaml beside this file, or a path to a powder file.
powder: A

control:
  jam_margin_fraction: 0.2         # omega is held below (1 - margin) * omega_jam
  omega_max_rpm: 120.0             # screw speed limit (the paper's tests span 10..120 rpm)
  u_max_mm_s: 30.0                 # traverse speed limit
  omega_ramp_rpm_s: 60.0           # rate limit on omega increases; decreases are immediate
  loop_rate_hz: 500.0              # real-time loop rate, 10..1000 Hz

can:
  interface: sim                   # sim: drives simulated in-process; vcan0: afsd-sim-drive; can0: the rig
  bitrate_kbit_s: 1000             # must match P3-01 on both drives (code 4 = 1 Mbit/s)

drives:
  screw:
    node_id: 1                     # P3-00 on the screw drive
    gear_ratio: 1.0                # motor revolutions per screw revolution
  traverse:
    node_id: 2                     # P3-00 on the traverse drive
    gear_ratio: 1.0                # motor revolutions per output revolution
    lead_mm_per_rev: 5.0           # traverse travel per output revolution

dds:
  domain_id: 0                     # DDS domain, 0..232; monitors and afsd-cmd must use the same one
  profile_file: fastdds-profile.xml  # Fast DDS XML profile (transports, security), relative to this file; omit for defaults
  telemetry_rate_hz: 50.0          # drive state, setpoint, prediction decimated to this rate (<= loop_rate_hz)
  health_rate_hz: 2.0              # loop health (transient-local)
  clean_shm_on_start: true         # remove Fast DDS shared-memory files left in /dev/shm by crashed processes
