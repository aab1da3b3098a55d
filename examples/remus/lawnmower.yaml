# 3-D path following on the REMUS 100 (docs/guidance3d.md): a lawnmower survey of 6 legs of
# 150 m, 50 m apart, alternating 10 m and 20 m depth, 25 m turns, at 1.5 m/s in a 0.3 m/s current
# at 45 deg to the legs, sensor noise on. The core keys are examples/remus/variable_depth.yaml's
# (the vertical plane's guidance and law); path3d, guidance3d, control3d and mission3d are the
# 3-D mission's own (auv_common.params3d).
#   auv-mission3d examples/remus/lawnmower.yaml --law robust,pid_los
/**:
  ros__parameters:
    use_sim_time: true
    scenario:
      duration: 1500.0       # s, a cap: the mission ends at its last waypoint (~860 s; in a
                             # head current pid_los's constant rpm needs up to ~1200 s)
      t_ss: 60.0             # s, steady-state window start for the metrics
    sim:
      dt: 0.01               # s, control period (100 Hz)
      substeps: 1            # RK4 steps per control period
      mode: lockstep         # lockstep | realtime
      real_time_factor: 1.0  # realtime mode only
      wrench_timeout: 5.0    # s wall, lockstep: warn when no wrench arrives
      on_wrench_timeout: wait  # wait (warn once, re-send the state) | abort
      wait_subscribers: 2    # lockstep: guidance + controller (the run scripts add the recorder)
      max_depth: 1000.0      # m, envelope
      max_pitch: 1.4         # rad, envelope (|theta|)
    plant:
      model: remus100        # 6-DOF, fins and propeller (docs/remus100.md)
    remus:
      coefficients: ''       # '': the packaged auv_vehicles/remus100.yaml
    current:                 # world frame; toward 'direction' clockwise from north
      speed: 0.3             # m/s
      direction: 0.7853981633974483  # rad: toward north-east, 45 deg to the legs
      vertical: 0.0          # m/s, down positive
      gm_mu: 0.0             # 1/s
      gm_sigma: 0.0          # m/s^1.5 (0: constant)
      seed: 1
    noise:                   # white noise std and constant bias per measured quantity
      seed: 2
      position_std: 0.05     # m (x, y)
      position_bias: 0.0
      depth_std: 0.01        # m
      depth_bias: 0.0
      attitude_std: 0.002    # rad (roll, pitch, yaw)
      attitude_bias: 0.0
      speed_std: 0.003  # m/s (u, v, w): a DVL
      speed_bias: 0.0
      water_speed_std: 0.01  # m/s (u_r, v_r, w_r): the DVL's water track
      water_speed_bias: 0.0
      rate_std: 0.002        # rad/s (p, q, r)
      rate_bias: 0.0
    allocation:
      k_psi: 2.0             # N m/rad, heading hold
      k_r: 2.0               # N m s/rad
      u_min: 0.3             # m/s: fins without authority below
    nominal:                 # vertical_nominal of remus100.yaml at 1.5 m/s (see the top)
      m11: 31.41
      m22: 65.98
      m33: 8.33
      d11: 0.1248
      d22: 66.97
      d33: 17.04
      du2: 6.112
      du3: 0.0
      dw2: 164.2
      dw3: 0.0
      dq2: 11.99
      dq3: 0.0
      B: 299.0
      l_cb: 0.0196
    initial:
      x: 0.0
      z: 12.0                # m: 2 m below the first leg
      theta: 0.0
      u: 1.5
      w: 0.0
      q: 0.0
    path:
      type: tanh             # tanh (eq. 30) | line | sine | waypoints (examples/missions/)
      tanh: {z0: 10.0, a: 0.5, s_c: 75.0, width: 25.0}
      line: {x0: 0.0, z0: 10.0, gamma: -0.05}
      sine: {z0: 10.0, amplitude: 2.0, wavelength: 80.0, phase: 0.0}
      waypoints:             # legs joined by arcs of radius [m]; the run ends at the last
        x: [0.0, 50.0, 100.0, 150.0]
        z: [10.0, 10.0, 12.5, 12.5]
        radius: 30.0
    guidance:
      k1: 1.0
      k2: 6.0
      delta_z: 10.0  # m: tuned on this file (docs/remus100.md)
      gamma: 0.15
      U_d: 1.5
      diff_omega: 2.0        # rad/s: alpha, beta differentiators; at 20 the heave and sway
      current_gain: 0.0      # speed policy off (docs/remus100.md, "Speed policy")
      current_omega: 0.5     # rad/s, its current estimate's bandwidth
                             # accelerations close a 0.5 Hz fin limit cycle (docs/guidance3d.md)
      s0: 0.0
      command_filter: auto   # auto (on for law robust) | on | off; docs/robust_law.md
      cf_omega: 10.0  # rad/s
      cf_q_max: 0.3          # rad/s
      cf_rate_max: 0.2  # rad/s^2: the stern planes' authority
    controller:
      law: robust            # the vertical plane's law of control3d.law robust
      k3: 10.0
      k4: 2.0
      kappa_u: 0.5           # smc gain; fsmc initial kappa_u0
      kappa_q: 0.3
      tau_u_max: 60.0        # N: the propeller's at 1.5 m/s
      tau_q_max: 3.5         # N m: the stern planes' at 1.5 m/s
      boundary_layer_u: 0.01
      boundary_layer_q: 0.005
      dob_omega_u: 1.0  # rad/s, robust only
      dob_omega_q: 0.3  # rad/s, robust only
      sigma_gain: 5.0  # 1/s^2, robust only (smc/fsmc use 1/gamma); tuned on the campaign
      state_timeout: 0.5     # s wall, realtime mode
    fuzzy:
      kappa_u_min: 0.0
      kappa_u_max: 2.0
      kappa_q_min: 0.0
      kappa_q_max: 2.0
      input_scale_u: 0.01
      input_scale_q: 0.01
      rate_u: 0.5
      rate_q: 0.5
      width: 0.25
    diagnostics:             # /diagnostics of every node (docs/diagnostics.md), wall time
      period: 1.0            # s between messages
      rejected_warn: 1       # inputs rejected within one period
      rejected_error: 100
      stall_warn: 2.0        # s without a step while a run is under way
      stall_error: 10.0
      wrench_wait_warn: 1.0  # s, sim: longest wait for the controller's answer
      wrench_wait_error: 5.0
      envelope_warn: 0.8     # sim: fraction of sim.max_depth / sim.max_pitch reached
      envelope_error: 0.95
      saturation_warn: 0.5   # controller: fraction of steps with a saturated wrench
      saturation_error: 0.95
      shortfall_warn: 0.25   # controller, actuated: |asked - achieved| / the law's limit
      shortfall_error: 0.75
      dropped_warn: 1        # recorder: messages DDS reports lost
      dropped_error: 100
    live:                    # live_bridge (auv_live): Foxglove WebSocket server
      host: 127.0.0.1        # loopback only unless you name another address
      port: 8765             # 0: any free port (the node logs the URL)
      topics: all            # all | scene (the /scene/* topics only)
      backlog: 1024          # messages per client; a slow client loses the oldest
      max_rate: 30.0         # Hz wall per topic forwarded (newest kept); 0: every message
    scene:                   # scene_node (auv_live): /scene/* for viewers, world_ned
      rate: 20.0             # Hz in sim time
      path_step: 0.25        # m of s between path samples
      hull_length: 1.6       # m, drawn hull: the REMUS 100
      hull_diameter: 0.19    # m
    path3d:
      type: lawnmower        # lawnmower | helix | waypoints
      lawnmower:
        leg_length: 150.0    # m
        spacing: 50.0        # m
        legs: 6
        depths: [10.0, 20.0] # m, cycled per leg
        turn_radius: 25.0    # m: REMUS turns no tighter than ~18 m
        heading: 0.0         # rad: leg 0 runs north
      initial:
        y: 2.0               # m: 2 m to starboard of the first leg
        psi: 0.0             # rad
    guidance3d:              # the horizontal plane (the vertical keeps guidance.*) and ALOS
      k2: 1.0                # 1/s
      delta_h: 10.0          # m
      gamma: 0.05
      command_filter: true
      cf_omega: 10.0         # rad/s
      cf_r_max: 0.15         # rad/s: about the rudder's authority at 1.5 m/s
      cf_rate_max: 0.2       # rad/s^2
      alos_delta_h: 20.0     # m: MSS SIMremus100.m
      alos_delta_v: 20.0     # m
      alos_gamma_h: 0.001    # rad/(m s)
      alos_gamma_v: 0.001
      alos_bound: 0.3490658503988659  # rad: 20 deg
      alos_omega: 1.2        # rad/s: the MSS LOS observer's K_f + sqrt(K_f), K_f = 0.5
    control3d:
      law: robust            # robust | pid_los | smc | fsmc
      k5: 8.0                # 1/s, robust, smc, fsmc: yaw rate (tuned on the campaign)
      kappa_r: 0.1           # rad/s^2, smc: yaw switching gain; fsmc: its start
      sigma_gain_h: 1.0      # 1/s^2
      dob_omega_r: 0.3       # rad/s
      tau_r_max: 3.5         # N m: the rudder's at 1.5 m/s, 15 deg
      pitch_omega: 0.8       # rad/s, pid_los: MSS SIMremus100.m
      pitch_zeta: 0.8
      heading_omega: 1.0     # rad/s
      heading_zeta: 1.0
      nomoto_T: 1.0          # s: MSS SIMremus100.m
      nomoto_K: 0.25         # 1/s
      integral_ratio: 0.1    # Ki = Kp omega / 10
    mission3d:
      leg_settle: 20.0       # s after a turn before a leg is scored
