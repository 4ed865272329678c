# omav configuration: the vehicle, its controllers, the simulated plant and the scenarios.
# Parsed once at start-up into fixed structs; every error names this file, the key and what
# was expected. Units are in the key names.

vehicle:
  # Controller model of the rigid body (paper eq. 4-5).
  mass_kg: 4.5
  inertia_kg_m2: [0.10, 0.10, 0.18]      # diagonal, or three rows of three
  gravity_m_s2: 9.81
  # Platform geometry (allocation matrix A of eq. 6). type radial: evenly spaced arms, each
  # with a rotor group tilting about the arm axis (the paper's hexagonal dodecacopter).
  # type explicit: a `units:` list with position_m, tilt_axis, thrust_dir0, rotors, spin,
  # tilt_locked, locked_angle_deg per unit.
  geometry:
    type: radial
    arms: 6
    arm_length_m: 0.3
    first_arm_angle_deg: 0.0
    rotors_per_unit: 2                   # coaxial pair
    spin: [1, -1]                        # +1 counter-clockwise, -1 clockwise
    tilt_locked: false                   # true: fixed-rotor platform, see locked_angles_deg
    locked_angles_deg: [0, 0, 0, 0, 0, 0]
  rotor:
    thrust_coeff_N_s2: 1.0e-5            # thrust = k_f ω²: 10 N at 1000 rad/s
    drag_coeff_Nm_s2: 1.6e-7             # reaction torque = k_m ω²
    speed_min_rad_s: 0.0                 # idle speed while armed
    speed_max_rad_s: 1000.0
  tilt_rate_limit_rad_s: 3.0             # servo slew-rate limit
  # Allocation (docs/allocation.md). pseudo_inverse: eq. 7, X = A⁺w (minimum Σ T_i²).
  # min_power: X = A⁺w + N z, z moving each tick towards the minimum of the rotors' shaft
  # power Σ k_m ω³ over the null space of A, with a thrust cap that keeps units off their
  # maximum; the pseudo-inverse is its fallback. Optional block (default pseudo_inverse).
  allocation:
    method: pseudo_inverse
    # min_power:                         # only with method: min_power; defaults shown
    #   newton_iterations: 3             # per 200 Hz tick, from the previous tick's solution
    #   smoothing_N: 0.05                # ε of (T² + ε²)^(3/4), the smoothed T^(3/2)
    #   thrust_cap_fraction: 0.95        # of a unit's maximum thrust
    #   thrust_floor_fraction: 0.1       # of it: keeps every tilting unit loaded (tilt defined)
    #   cap_penalty_1_N: 100.0           # weight of the cap
    #   null_tilt_rate_fraction: 0.5     # of tilt_rate_limit_rad_s the null-space motion may use
  wrench_limits:                         # body-frame box limits (eq. 15), per axis
    force_N: [40.0, 40.0, 90.0]
    torque_Nm: [6.0, 6.0, 4.0]

pd:
  # Gains as closed-loop dynamics (scaled by mass and inertia): 1/s² and 1/s.
  kp_pos_1_s2: [16.0, 16.0, 16.0]
  kd_pos_1_s: [7.2, 7.2, 7.2]
  kp_att_1_s2: [100.0, 100.0, 100.0]
  kd_att_1_s: [18.0, 18.0, 18.0]

sim:
  physics_rate_hz: 1000.0
  state_rate_hz: 200.0
  rotor_time_constant_s: 0.02
  servo_time_constant_s: 0.02
  seed: 1
  noise:                                 # 1σ sensor noise on the state input
    position_m: 0.002
    attitude_deg: 0.2
    velocity_m_s: 0.02
    rate_rad_s: 0.01
  # The ground, for runs that start landed (omav_sim --mission, omav_fc waiting for `arm`; the
  # --scenario runs start in the air without it). Flat and level; contact model in
  # sim_hal/plant/ground.hpp (inelastic, no tipping, static friction while resting).
  ground:
    z_m: 0.0                             # world z of the CoM when landed (gear height included)
    start_x_m: 0.0                       # where the vehicle stands at the start (CoM, world)
    start_y_m: 0.0
    start_yaw_rad: 0.0                   # heading at the start, about +z_W
  # `--disturbance default`: the project's standard set (results compare across the project).
  # `--disturbance off` zeroes everything in this block (actuator dynamics and noise stay).
  disturbance:
    force_W_N: [1.0, -0.5, -2.0]         # constant world force
    torque_B_Nm: [0.0, 0.0, 0.5]         # constant body torque (the paper's unmodeled yaw torque)
    gust_std_N: 0.0                      # Ornstein-Uhlenbeck gusts in the world frame
    gust_time_constant_s: 2.0
    mass_scale: 1.05                     # plant mass / model mass
    inertia_scale: 1.10                  # plant inertia / model inertia
    thrust_coeff_scale: 1.0              # plant k_f / model k_f
    com_offset_m: [0.0, 0.0, 0.0]        # true CoM relative to the model's
    # Attitude-dependent (rotor–airframe interference, issue 16): with γ the angle between body
    # z and world z, Δf_B = (1 − cos γ)·tilt_force_B_N, Δτ_B = (1 − cos γ)·tilt_torque_B_Nm
    # (the values at 90° of tilt; twice them upside down; 0 level). sim_hal/plant/plant_params.hpp
    tilt_force_B_N: [0.0, 0.0, -3.0]     # thrust lost to downwash on the airframe
    tilt_torque_B_Nm: [0.0, 0.2, 0.0]
    # A world-force step at step_time_s (plant time = flight time of --scenario runs): the
    # observer's settling test (docs/steep-attitude.md). Zero: no step.
    step_time_s: 0.0
    step_force_W_N: [0.0, 0.0, 0.0]

# Scenarios for omav_sim --scenario NAME. type harmonic: each position axis and ZYX Euler
# angle is offset + amplitude·sin(2π s / period), s the path phase that ramps from rest to
# unit speed over ramp_s. type step: position then attitude steps from hover. type rotation:
# see flip below.
scenarios:
  figure8:                               # the paper's standard 6-DoF trajectory
    type: harmonic
    duration_s: 30.0
    ramp_s: 3.0
    position_offset_m: [0.0, 0.0, 1.0]
    position_amplitude_m: [1.0, 0.5, 0.0]
    position_period_s: [10.0, 5.0, 10.0]
    euler_amplitude_rad: [0.3, 0.2, 0.2]   # yaw, pitch, roll
    euler_period_s: [10.0, 4.0, 5.0]
  figure8-fast:                          # half the period, twice the attitude amplitudes
    type: harmonic
    duration_s: 20.0
    ramp_s: 3.0
    position_offset_m: [0.0, 0.0, 1.0]
    position_amplitude_m: [1.0, 0.5, 0.0]
    position_period_s: [5.0, 2.5, 5.0]
    euler_amplitude_rad: [0.6, 0.4, 0.4]
    euler_period_s: [5.0, 2.0, 2.5]
  translation:                           # pure translation at constant attitude (Fig. 9-10)
    type: harmonic
    duration_s: 30.0
    ramp_s: 3.0
    position_offset_m: [0.0, 0.0, 1.0]
    position_amplitude_m: [1.0, 1.0, 0.0]
    position_period_s: [10.0, 20.0, 10.0]
    euler_amplitude_rad: [0.0, 0.0, 0.0]
    euler_period_s: [10.0, 10.0, 10.0]
  hover:
    type: harmonic
    duration_s: 10.0
    ramp_s: 0.0
    position_offset_m: [0.0, 0.0, 1.0]
    position_amplitude_m: [0.0, 0.0, 0.0]
    position_period_s: [10.0, 10.0, 10.0]
    euler_amplitude_rad: [0.0, 0.0, 0.0]
    euler_period_s: [10.0, 10.0, 10.0]
  # Steep-attitude / omnidirectional scenarios (issue 16, docs/steep-attitude.md).
  # The figure eight with ±60° of roll and pitch, at half the speed of figure8 (periods ×2):
  # at figure8's periods the servos' 3 rad/s slew limit is exceeded and the vehicle is lost.
  figure8-steep:
    type: harmonic
    duration_s: 60.0
    ramp_s: 3.0
    position_offset_m: [0.0, 0.0, 1.0]
    position_amplitude_m: [1.0, 0.5, 0.0]
    position_period_s: [20.0, 10.0, 20.0]
    euler_amplitude_rad: [0.3, 1.0471975511965976, 1.0471975511965976]   # 60°
    euler_period_s: [20.0, 8.0, 10.0]
  # type rotation: hover at position_m; from start_s the attitude turns by angle_deg about the
  # body axis axis_B within rotation_time_s (C³ septic profile, any attitude: no Euler angles).
  # Both need the body force box widened (vehicle.wrench_limits.force_N x, y: 40 N < m g at
  # 90° of roll or pitch; docs/steep-attitude.md): their `set:` does it when they are flown
  # (`set:` takes --set's "key.path=value" overrides; the command line's --set still wins).
  flip:                                  # one full turn about the body x axis (roll), in 12 s:
    set: ["vehicle.wrench_limits.force_N=[60.0,60.0,90.0]"]
    type: rotation                       # faster, the tilts outrun their 3 rad/s slew limit;
    duration_s: 16.0                     # about body y the x-arm units must reverse thrust
    position_m: [0.0, 0.0, 1.0]          # (a π tilt jump) at 90°: lost with the pseudo-inverse,
                                         # flown in 12 s with allocation method min_power
    axis_B: [1.0, 0.0, 0.0]
    angle_deg: 360.0
    start_s: 1.0
    rotation_time_s: 12.0
  # hover-90 is marginal: at 90° the x-arm units carry ~0 thrust and their tilt is undefined;
  # it holds with the default disturbances (the tilt term loads them), lost with them off,
  # unless vehicle.allocation.method is min_power (its thrust floor keeps them loaded).
  hover-90:                              # pitch up to 90° in 3 s, then hover there
    set: ["vehicle.wrench_limits.force_N=[60.0,60.0,90.0]"]
    type: rotation
    duration_s: 10.0
    position_m: [0.0, 0.0, 1.0]
    axis_B: [0.0, 1.0, 0.0]
    angle_deg: 90.0
    start_s: 1.0
    rotation_time_s: 3.0
  step:
    type: step
    duration_s: 8.0
    start_position_m: [0.0, 0.0, 1.0]
    position_step_time_s: 1.0
    position_step_m: [0.5, 0.0, 0.0]
    attitude_step_time_s: 4.0
    attitude_step_euler_rad: [0.3, 0.0, 0.0]

# Onboard runtime (omav_fc, issue 5): thread rates, real-time attributes, failsafe thresholds.
# What the OS refuses (SCHED_FIFO without CAP_SYS_NICE/RLIMIT_RTPRIO, mlockall without
# CAP_IPC_LOCK, affinity to a missing CPU) is reported and falls back to SCHED_OTHER.
runtime:
  nmpc_rate_hz: 100                      # NMPC thread (ControlTask)
  allocation_rate_hz: 200                # allocation/output thread (AllocationTask, EKF, PD failsafe)
  sim_rate_hz: 1000                      # --hal sim: plant stepping thread (wall clock)
  status_rate_hz: 1                      # status line of the telemetry thread
  lock_memory: true                      # mlockall(MCL_CURRENT | MCL_FUTURE)
  # SCHED_FIFO priority 1..99, cpu -1 = no affinity, phase_us = release offset within the
  # period: the plant steps (and samples) at 0; the allocation reads the sample at +0.3 ms,
  # gates it through the EKF and forwards it; the NMPC plans from it at +0.5 ms (from the
  # sample's time, so the plan is not late) and hands the plan over after its feedback;
  # the allocation's second stage (output_phase_us, optional: without it the allocation
  # applies a plan at its next tick, +5 ms) writes the command made with it at +1.1 ms.
  # Threads sharing a CPU never wake at the same instant.
  threads:
    nmpc:       {fifo: true, priority: 79, cpu: 1, prefault_stack_kib: 512, phase_us: 500}
    allocation: {fifo: true, priority: 80, cpu: 0, prefault_stack_kib: 256, phase_us: 300, output_phase_us: 1100}
    sim:        {fifo: true, priority: 81, cpu: 0, prefault_stack_kib: 256, phase_us: 0}  # with alloc
  failsafe:
    stale_state_periods: 3               # state older than 3 NMPC periods (30 ms) is stale
    nmpc_bad_cycles: 15                  # > 15 NMPC cycles (150 ms) overrun/failed/silent → PD;
                                         # longer than the ~100 ms core freezes of the dev VM
    actuator_error_cycles: 10            # 10 consecutive HAL write errors → failsafe
    actuator_disarm_cycles: 200          # 1 s of write errors → disarm
    hold_timeout_s: 1.0                  # failsafe without a usable state → disarm after 1 s
    recovery_cycles: 100                 # 0.5 s healthy ends a state/NMPC failsafe (0 = latched)

# CAN actuator HAL (omav_fc --hal can, issue 6): DroneCAN (UAVCAN v0) over SocketCAN.
# Per 200 Hz tick: one esc.RawCommand (12 ESCs: 4 frames) + one actuator.ArrayCommand
# (6 servos: 4 frames); NodeStatus heartbeat every node_status_period_s.
can:
  iface: vcan0
  node_id: 100                           # our DroneCAN node id (1..127)
  priorities: {esc: 4, servo: 5, status: 20}   # 0 highest .. 31 lowest
  sndbuf_bytes: 4096                     # kernel tx budget; full queue → frame dropped, counted
  rx_fifo_priority: 82                   # receive thread SCHED_FIFO (≥ allocation's 80), 0: off
  node_status_period_s: 1.0
  escs:
    slots: 12                            # RawCommand length
    index: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]   # per rotor (unit-major): RawCommand slot
    direction: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1] # -1: negative raw (reverse rotation)
    speed_min_rad_s: 0.0                 # ω ≤ 0 → raw 0; else linear (speed_min, raw_min) ..
    speed_max_rad_s: 1000.0              # .. (speed_max, raw_max), clamped
    raw_min: 0
    raw_max: 8191
  servos:
    actuator_id: [0, 1, 2, 3, 4, 5]      # per tilt unit
    sign: [1, 1, 1, 1, 1, 1]             # position command = sign·α + offset
    offset_rad: [0, 0, 0, 0, 0, 0]
  telemetry:
    required: true                       # silence (no esc/actuator Status) is a fault
    esc_timeout_s: 0.1
    servo_timeout_s: 0.1
    esc_error_limit: 10                  # error_count rise since first report
    tilt_error_limit_rad: 0.2            # |commanded − reported| above this ...
    tilt_error_time_s: 0.5               # ... for longer than this: fault
    health_fault_fails_write: true       # faults surface as HAL write errors (failsafe input)
  state_input:                           # UDP state samples (--state-port; drivers/udp_state)
    source: any                          # any, A.B.C.D or A.B.C.D:PORT: other senders dropped
    max_position_m: 1000.0               # plausibility (norms; beyond, NaN, inf: rejected)
    max_velocity_m_s: 50.0
    max_rate_rad_s: 35.0
    max_quat_norm_error: 0.05            # | |q| - 1 |
    stamp_future_tolerance_s: 0.002      # stamp vs CLOCK_MONOTONIC at receive: ahead by more,
    stamp_max_age_s: 0.1                 # or older than this: rejected (counted)

# Disturbance observer (paper section III-C, eq. 16-19; issue 4): error-state EKF on pose,
# twist, Δf (world) and Δτ (body). See core/estimation/ekf_params.hpp for every number.
ekf:
  # THE response knob: time constant (s) of the slowest mode of the filter's velocity→Δf and
  # rate→Δτ loops; the disturbance random-walk PSDs (eq. 17) are derived from it in closed form
  # (core/estimation/disturbance_tuning.hpp). Smaller: faster, noisier. Chosen with
  # tools/ekf_sweep (step-convergence time vs estimate noise, out/ekf_sweep/).
  disturbance_time_constant_s: 0.25
  nominal_measurement_rate_hz: 200.0     # rate the knob refers to (= sim.state_rate_hz)
  gate_probability: 0.9999               # 6-dof chi-square gate on pose and on twist (NIS 27.9)
  gate_recovery_samples: 5               # this many consecutive rejections = lock-out: re-inflate
                                         # P by the prior, fuse ungated until the gate passes again
  max_measurement_age_s: 0.05            # older samples: prediction only (counted late)
  # Which filter (issue 16, docs/steep-attitude.md): rigid_body = the paper's (the allocation's
  # wrench acts at once, disturbance_time_constant_s above); actuator_lag = the wrench acts
  # through a first-order lag (rotor/servo, keep equal to sim.rotor_time_constant_s) and the
  # filter uses the faster knob below (core/estimation/disturbance_ekf.hpp).
  observer: rigid_body
  actuator_lag:
    time_constant_s: 0.02
    disturbance_time_constant_s: 0.1
  process_noise:                         # √PSD of white noise on the model (unmodelled accel.)
    accel_m_s2_rt_s: 0.01
    ang_accel_rad_s2_rt_s: 0.02
  measurement_noise:                     # 1σ per sample and axis; keep equal to sim.noise
    position_m: 0.002
    attitude_deg: 0.2
    velocity_m_s: 0.02
    rate_rad_s: 0.01
  initial_std:                           # prior at reset (first valid sample)
    position_m: 0.01
    velocity_m_s: 0.05
    attitude_deg: 1.0
    rate_rad_s: 0.02
    force_N: 1.0                         # 3 N made d̂ jump in ~30 ms at start: tilt-rate spike
    torque_Nm: 0.2

# Operator interface (omav_fc, issue 12; docs/operator-protocol.md): omav_ctl sends one
# command line per connection to this Unix socket. Whoever may write the socket file may
# command the vehicle: its mode and group decide it (others never get write: refused).
operator:
  socket_path: /run/omav/omav_fc.sock   # absolute, <= 107 bytes; its folder must exist
  socket_mode: 0660                      # octal; owner rw required, no write for others
  socket_group: ""                       # group of the socket file; "" = omav_fc's group
  max_clients: 4                         # connections served at once; more: too_many_clients
  max_line_bytes: 512                    # a longer request line: line_too_long, closed
  client_timeout_s: 5.0                  # no complete line within this: timeout, closed
  trajectory_slots: 3                    # `track FILE` trajectories held at once (3.5 MB each)

# Flight modes (issue 12; app/flight/mode_machine.hpp, docs/flight-modes.md): what takeoff,
# land, hold, goto and track plan, the pre-arm checks and the degraded-state rule. Every plan is
# made inside the NMPC's own wrench and wrench-rate bounds (nmpc: below) times `margin`.
flight:
  reference:
    margin: 0.8                          # fraction of the NMPC's force/torque bounds a plan may use
    rate_margin: 0.3                     # ... of its force-rate/torque-rate bounds, (0.05, 1]: see below
    min_duration_s: 1.0                  # shortest go-to / blend tried (gentler than the bounds allow)
    max_duration_s: 20.0                 # none feasible up to this: the command is refused
  failsafe_min_duration_s: 2.0           # a failsafe's stop / landing blend lasts at least this
  takeoff:
    height_m: 1.0                        # `takeoff` without Z: climb this far above the start
    max_height_m: 10.0                   # `takeoff Z` above this is refused
    climb_rate_m_s: 0.5                  # peak vertical speed
    accel_m_s2: 0.5                      # peak vertical acceleration
  land:
    descent_rate_m_s: 0.3                # final descent speed (until touchdown)
    accel_m_s2: 0.5                      # peak vertical acceleration reaching it
  touchdown:                             # in land: |v_z| below max_speed_m_s while the reference
    max_speed_m_s: 0.1                   # is min_lag_m below the vehicle, for time_s: touchdown,
    min_lag_m: 0.05                      # disarm
    time_s: 0.5
  prearm:                                # `arm` needs, over the last window_s: no sample withheld,
    window_s: 1.0                        # at least min_sample_rate_hz new samples; and the vehicle
    min_sample_rate_hz: 50.0             # at rest all that time (|v| and |w| below these)
    max_speed_m_s: 0.1
    max_rate_rad_s: 0.1
  degraded:                              # flying: more than max_withheld_fraction of the new samples
    window_s: 1.0                        # of the last window_s withheld (invalid, stale, future,
    max_withheld_fraction: 0.3           # gated): land

# ROS 2 over DDS (issue 13; docs/ros2-wire.md; app/omav_fc/dds_node.hpp): omav_fc's DDS node, a
# non-real-time thread speaking ROS 2's wire protocol through Cyclone DDS. Odometry replaces the
# HAL's state input only with `omav_fc --state dds`. Cyclone reads its network configuration
# from CYCLONEDDS_URI (tests: config/cyclonedds-loopback.xml, loopback only).
dds:
  enabled: false                         # start the DDS node (--state dds turns it on too)
  domain_id: 0                           # ROS_DOMAIN_ID of the ROS 2 side, 0..232
  namespace: omav                        # topics /omav/... (DDS rt/omav/...)
  world_frame_id: world                  # odometry header.frame_id must be this; outputs' world frame
  body_frame_id: base_link               # odometry child_frame_id must be this; outputs' body frame
  sender_clock_estimate: true            # map header.stamp by the least-delay offset estimate;
                                         # false: the sender stamps on this host's CLOCK_MONOTONIC
  odometry_max_age_s: 0.1                # older on arrival (after the mapping): refused, counted
  odometry_future_tolerance_s: 0.002     # stamped later than now + this: refused, counted
  poll_rate_hz: 1000                     # DDS thread loop: odometry waits at most 1/rate for it
  fifo_priority: 70                      # SCHED_FIFO of the odometry path (DDS io thread, sim mocap),
                                         # 0..78 (below the RT threads); 0: SCHED_OTHER; --no-rt: 0
  cpu: 1                                 # CPU of every DDS thread (io, command, sim mocap, Cyclone's
                                         # own): not the allocation's/sim's CPU 0, where the loopback
                                         # receive path (a softirq on the sender's CPU) delayed the
                                         # 1 kHz sim thread's wake-ups; -1: any CPU. docs/runtime-measurements.md
  odometry_handover: listener            # listener: Cyclone's delivering thread hands the sample
                                         # over (one hop less, independent of the io thread's
                                         # writes); io_thread: the io thread's waitset. docs/ros2-wire.md
  rates_hz:                              # output topics
    status: 10                           # diagnostic_msgs/DiagnosticStatus
    predicted_path: 10                   # nav_msgs/Path
    reference: 50                        # geometry_msgs/PoseStamped
    wrench: 50                           # geometry_msgs/WrenchStamped (commanded)
    disturbance: 50                      # geometry_msgs/WrenchStamped (estimated)
    actuators: 50                        # sensor_msgs/JointState

# NMPC (paper section III-B, eq. 9-15; issue 3). Real-time iteration, multiple shooting,
# Riccati interior-point QP. Weights are the diagonals of Q (on h of eq. 12: wrench minus its
# feed-forward, position, world velocity, q_err of eq. 13, body rate) and R (wrench rates).
nmpc:
  horizon_steps: 20                      # N; compiled sizes: 10, 20
  dt_s: 0.05                             # Δt (N·Δt = 1 s, as the paper)
  integrator_substeps: 2                 # RK4 steps per interval (exact sensitivities)
  weights:                               # tuned in omav_sim figure8 --disturbance off
    q_force: [0.0, 0.0, 0.0]             # on f − f_ref
    q_torque: [0.0, 0.0, 0.0]            # on τ − τ_ref
    q_position: [2000.0, 2000.0, 30000.0]
    q_velocity: [50.0, 50.0, 200.0]
    q_attitude: [5000.0, 5000.0, 5000.0]
    q_rate: [50.0, 50.0, 50.0]
    r_force_rate: [1.0e-3, 1.0e-3, 1.0e-3]
    r_torque_rate: [1.0e-2, 1.0e-2, 1.0e-2]
  bounds:
    # `vehicle`: vehicle.wrench_limits (eq. 15, symmetric). Paper Fig. 10 (lateral
    # a_max = 0.2 m/s², m = 4.5 kg): --set nmpc.bounds.force_max_B_N=[0.9,0.9,90.0]
    force_max_B_N: vehicle
    force_min_B_N: vehicle               # vehicle: −force_max_B_N
    torque_max_B_Nm: vehicle
    force_rate_max_B_N_s: [200.0, 200.0, 200.0]    # eq. 14
    torque_rate_max_B_Nm_s: [40.0, 40.0, 40.0]
  # box: the wrench is bounded by the boxes above only (eq. 14-15). envelope: also by each
  # tilt unit's thrust (idle .. maximum, from vehicle.rotor speeds) and servo slew rate
  # (vehicle.tilt_rate_limit_rad_s), as rows through A⁺, re-linearised every tick
  # (docs/envelope.md). Default box (envelope measured no worse on figure8 and figure8-fast
  # only). A vehicle whose box lets the allocation saturate: the 10 kg variant,
  #   omav_sim --scenario figure8-fast --set vehicle.mass_kg=10.0
  #            --set vehicle.wrench_limits.force_N=[40.0,40.0,115.0]
  # box: 91 % of ticks saturated, vehicle lost; envelope: 0 %, flown (docs/envelope.md).
  wrench_constraints: box
  envelope:
    thrust_margin_fraction: 0.03         # of a unit's maximum thrust kept free
    tilt_rate_margin_fraction: 0.1       # of tilt_rate_limit_rad_s kept free
    tilt_row_min_thrust_fraction: 0.05   # no tilt-rate row below this fraction of max thrust
  terminal_care: true                    # Q_N from the CARE at hover (else Q_N = Q)
  sqp_iterations: 1                      # 1 = real-time iteration
  apply: interpolate                     # interpolate: f_0 + u_0 (t − t_0); zoh: f_1 (paper)
  actuator_lead_s: 0.025                 # interpolate: steer to f + lead·ḟ (rotor/servo lag)
  qp_max_iterations: 25
  qp_tolerance: 1.0e-6
  qp_warm_start_min: 1.0e-8              # floor on warm-started multipliers of inactive bounds
  qp_warm_start_slack_min: 1.0           # warm start: bounds with a smaller slack re-open to it
  qp_warm_start_near_min: 1.0e-3         # ... with their multipliers raised to >= this
  qp_feedback_budget_us: 200             # feedback QP time budget, us of the NMPC thread's CPU
                                         # time (0: none; the dev VM's value, a fraction of the
                                         # period on the vehicle); on expiry the projected last
                                         # iterate is flown and counted (deadline_exits)
