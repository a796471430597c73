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
  rt_priority: 80                  # SCHED_FIFO priority of the loop (1..99) when permitted; else normal scheduling

can:
  interface: sim                   # sim: drives simulated in-process; vcan0: afsd-sim-drive; can0: the rig
  bitrate_kbit_s: 1000             # must match P3-01 on both drives (code 4 = 1 Mbit/s) and the interface's
                                   # bit rate, checked at start (not on vcan, which has none)
  recovery_check_interval_ms: 100  # while the interface is down, re-check it this often
  # After this long in bus-off the daemon restarts the interface itself (IFLA_CAN_RESTART on a CAN
  # controller, link down/up on vcan), logged and alarmed (0xA01A); needs CAP_NET_ADMIN. 0: it does
  # not, and the kernel's own restart (restart-ms: RestartSec= of config/80-afsd-can0.network)
  # recovers a controller. Use one or the other: the kernel refuses a restart while restart-ms is set.
  bus_off_restart_ms: 0

# CANopen master (optional section; these are the defaults).
canopen:
  sync_period_us: 2000             # SYNC on an absolute schedule; not shorter than one loop period
  sdo_timeout_ms: 100              # per SDO request
  sdo_retries: 2                   # re-sends after a timeout (an abort is final)
  boot_timeout_ms: 2000            # wait for a drive's boot-up message; ASD-A2s take hundreds of ms
  boot_retries: 2                  # further NMT resets after a boot timeout
  heartbeat_producer_period_ms: 100   # written to 0x1017 of each drive; 0 turns heartbeats off
  heartbeat_consumer_timeout_ms: 250  # no heartbeat this long: heartbeat lost, safe stop
  # The master's own heartbeat (0x700 + master_node_id). At boot each drive gets a consumer for it
  # (0x1016) and the reaction quick stop (0x6007 = 3), both read back: when the daemon dies or hangs,
  # each drive quick-stops by itself after its timeout and waits, disabled, for the next boot.
  master_node_id: 127              # 1..127, not a drive's node_id
  master_heartbeat_period_ms: 100  # 0: none, and the drives do NOT stop by themselves without the master
  screw_consumer_timeout_ms: 300   # at least twice the period; the screw's not above the traverse's,
  traverse_consumer_timeout_ms: 400   # so the screw stops no later than the traverse
  # Drive identity: at boot the master reads 0x1018 (vendor ID, product code, revision, serial) and
  # 0x1008 (device name) of each drive and logs them; a drive whose vendor ID or product code (or,
  # when set, serial) differs is not enabled (alarm 0xA017): swapped node IDs or a replaced drive.
  # Hex (0x...) or decimal. 0x000001DD is Delta Electronics' vendor ID; the product code 0x000A2000
  # is ASSUMED (no ASD-A2-M CANopen EDS at hand): read 0x1018 sub 2 of your drive (the boot log
  # shows it) and set it here. Serials: off when absent; set them to tie each role to one drive.
  screw_expected_vendor_id: 0x000001DD
  screw_expected_product_code: 0x000A2000
  # screw_expected_serial_number: 1      # 0x1018 sub 4 of the screw drive
  traverse_expected_vendor_id: 0x000001DD
  traverse_expected_product_code: 0x000A2000
  # traverse_expected_serial_number: 2   # 0x1018 sub 4 of the traverse drive

drives:
  screw:
    node_id: 1                     # P3-00 on the screw drive
    gear_ratio: 1.0                # motor revolutions per screw revolution
    # Unconfirmed for the ASD-A2-M (seen for the A2-E): check against your drive's manual.
    velocity_unit_rpm: 0.1         # unit of 0x606C / 0x60FF
    torque_unit_percent: 0.1       # unit of 0x6077, % of rated torque
    profile_acceleration_drive_units: 200   # 0x6083, written at boot (unit unconfirmed)
    profile_deceleration_drive_units: 200   # 0x6084, written at boot (unit unconfirmed)
  traverse:
    node_id: 2                     # P3-00 on the traverse drive
    gear_ratio: 1.0                # motor revolutions per output revolution
    lead_mm_per_rev: 5.0           # traverse travel per output revolution
    # Unconfirmed for the ASD-A2-M (seen for the A2-E): check against your drive's manual.
    velocity_unit_rpm: 0.1         # unit of 0x606C / 0x60FF
    torque_unit_percent: 0.1       # unit of 0x6077, % of rated torque
    profile_acceleration_drive_units: 200   # 0x6083, written at boot (unit unconfirmed)
    profile_deceleration_drive_units: 200   # 0x6084, written at boot (unit unconfirmed)

dds:
  domain_id: 0                     # DDS domain, 0..232; monitors and afsd-cmd must use the same one
  profile_file: fastdds-profile.xml  # Fast DDS XML profile (transports, security), relative to this file; omit for defaults
  telemetry_rate_hz: 50.0          # drive state, setpoint, prediction decimated to this rate (<= loop_rate_hz)
  health_rate_hz: 2.0              # loop health (transient-local)
  clean_shm_on_start: true         # remove Fast DDS shared-memory files left in /dev/shm by crashed processes
  ros2_naming: false               # true: ROS 2 names on the wire (topics rt/afsd/..., types afsd::msg::dds_::X_) for ROS 2 nodes; tools follow it

# Simulated drives: afsd-sim-drive and can.interface: sim (optional section; these are the defaults).
simulation:
  boot_delay_ms: 300               # power-on / NMT reset to boot-up message
  acceleration_limit_rpm_s: 6000.0 # motor-side velocity ramp
  quick_stop_deceleration_rpm_s: 20000.0
  torque_limit_percent: 300.0      # drive torque saturation (a jammed screw sits here)
  overload_torque_percent: 200.0   # above this for overload_time_ms the drive raises AL006
  overload_time_ms: 500
  idle_torque_percent: 5.0         # screw running empty
  torque_rise_percent: 10.0        # screw torque above idle at RF = RF_crit / 2; steep towards RF_crit
  jam_clear_reverse_angle_deg: 180.0  # the screw must turn back this far to clear a jam
  traverse_friction_torque_percent: 10.0
  screw_serial_number: 1           # 0x1018 sub 4 the simulated screw drive answers (afsd-sim-drive too)
  traverse_serial_number: 2        # the simulated traverse's
  # control_socket: /run/afsd-feeder/sim.sock   # fault commands (see drivers/sim/sim_control.hpp); off when absent

# The flight recorder and the event log (optional section; these are the defaults; docs/recorder.md).
# The loop keeps the last window_s of CAN frames and of its own samples; on a jam, a drive fault, a safe
# stop, SIGTERM after an alarm or `afsd-cmd dump` they are written to <state_dir>/recordings/. Every
# alarm, command, lifecycle change and calibration goes to <state_dir>/events.jsonl.
recorder:
  # state_dir: /var/lib/afsd-feeder   # default $STATE_DIRECTORY (the unit's StateDirectory=), $XDG_STATE_HOME/afsd-feeder, ~/.local/state/afsd-feeder
  window_s: 30.0                   # seconds of history in each recording, 1..600
  max_recordings: 20               # recordings kept, 1..10000; the oldest are deleted first
  max_recordings_mb: 512           # and all recordings together at most this size, 1..1000000
  event_fsync_interval_ms: 100     # events are written and fsync'ed in batches this often: a crash loses at most this much
  event_log_rotate_mb: 16          # events.jsonl is rotated to events.1.jsonl at this size, 1..100000
  event_log_files: 5               # rotated event logs kept, 1..1000; the oldest is deleted

# Jam detection and clearing (optional section; these are the defaults). A jam is screw torque above
# torque_limit_percent for torque_hold_ms, or rising faster than torque_slope_percent_s as long, or the
# drive's overload alarm (AL006). Then: stop, reverse by reverse_angle_deg, forward by
# forward_angle_deg, resume at resume_factor of the speed at the jam; after max_tries jams without
# clean_interval_s of clean feeding in between, a safe stop that waits for the operator's clear-jam.
jam:
  torque_limit_percent: 80.0
  torque_hold_ms: 100.0
  torque_slope_percent_s: 800.0
  slope_window_ms: 50.0
  stopped_omega_rpm: 0.5
  stop_timeout_ms: 2000.0
  reverse_rpm: 30.0
  reverse_angle_deg: 360.0
  forward_rpm: 30.0
  forward_angle_deg: 360.0
  resume_factor: 0.7
  clean_interval_s: 10.0
  max_tries: 3

# What a careful master believes of the drives' samples on a bus that may carry junk (optional
# section; these are the defaults). A TPDO of the wrong length is never decoded. A sample beyond
# these limits, or whose speed rises (or torque changes) faster than the limits allow since the last
# good sample, is dropped and the last good one held; the screw may stop at once (a jam stalls it).
# implausible_in_a_row_max samples in a row from one drive: bus-integrity alarm and safe stop.
plausibility:
  screw_speed_max_rpm: 300.0       # at least control.omega_max_rpm and the jam manoeuvre's speeds
  screw_acceleration_max_rpm_s: 20000.0
  traverse_speed_max_mm_s: 100.0   # at least control.u_max_mm_s
  traverse_acceleration_max_mm_s2: 2000.0
  torque_max_percent: 350.0        # the ASD-A2 saturates at 300 % (simulation.torque_limit_percent)
  torque_slew_max_percent_s: 300000.0   # 300 % in 1 ms: the drive's current loop is no faster
  implausible_in_a_row_max: 10
  emcy_max_per_s: 10.0             # EMCYs of one drive beyond this in one second are junk

# The DEM twin (optional section; these are the defaults). The feeder case uses the rig: section above
# and the powder in use; the daemon runs it for the present operating point in a background thread
# (mode: thread), hands refitted model coefficients to the loop, and publishes afsd/dem_result.
dem:
  mode: thread                     # thread | off | remote (requests to afsd-dem worker processes over DDS)
  outlet: straight                 # straight | contracting (the paper's section 4 funnel, which jams worse)
  funnel_wall_thickness_mm: 2.0    # ASSUMED (not in the paper): the funnel's flat bottom face, D_i to D_i + 2 x this; the gap is measured from it
  screw_bottom_above_outlet_mm: 4.0   # ASSUMED (not in the paper): cell I is the 4 mm between it and the outlet
  blade_turns: 3.0                 # blade length in pitches above the screw's bottom end (3: up to the fill level)
  fill_height_mm: 28.0             # ASSUMED: bed level above the outlet, kept by feeding from the top
  contracting_outlet_diameter_mm: 12.0   # ASSUMED: outlet of the contracting funnel
  removal_downstream_mm: 2.0       # delivered powder rides the base and is removed this far downstream of the funnel
  duration_s: 1.5                  # simulated time per operating point (the most, with until_steady)
  transient_s: 0.1                 # start-up skipped by every average
  until_steady: true               # stop once cell I packing, MFR and base force have reached a plateau
  steady_window_s: 0.2             # the plateau rule compares the means of the last two windows this long,
  steady_tolerance_fraction: 0.05  # and calls the run steady when their MFR and base force agree within this share
  steady_phi_tolerance: 0.005      # and their cell I packing fractions within this
  rayleigh_fraction: 0.2           # time step as a fraction of the Rayleigh time of the smallest particle
  phi_jam: 0.6                     # jammed: time-averaged cell I packing fraction above this (section 3.1.2)
  threads: 1                       # engine threads for one operating point (the loop keeps a core)
  max_bed_particles: 100000        # a settled bed estimated to need more is refused (powder C at its real size: millions)
  rerun_u_mm_s: 2.0                # run the point again when U moves this much,
  rerun_omega_rpm: 10.0            # or omega this much,
  rerun_gap_mm: 0.25               # or the gap this much
  # cache_dir: /var/cache/afsd-feeder   # settled beds; default $CACHE_DIRECTORY, $XDG_CACHE_HOME/afsd-feeder, ~/.cache/afsd-feeder
  # measured_points_file: measured.csv  # u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed rows for the calibration
  calibration_min_points_per_branch: 3   # refit phi_gap / phi_screw_eta only from at least this many points
                                   # on its side of the knee (and only when the change exceeds its standard error)
  remote_timeout_s: 1800.0         # remote: a request without a result this long goes to another worker
