# The paper's problem on a vehicle that exists: the REMUS 100 (docs/remus100.md) follows a
# variable-depth path 5 -> 15 m at 1.5 m/s, starting 2 m off it, into a 0.3 m/s head current,
# with its sensors' noise on. The nominal coefficients are the REMUS model reduced to the
# vertical plane: auv_vehicles.remus100.vertical_nominal(U = 1.5 m/s, u_span 0.5, w_span 0.2,
# q_span 0.3 rad/s, 41 points), to 4 significant digits (tests/test_remus_loop.py).
/**:
  ros__parameters:
    use_sim_time: true
    scenario:
      duration: 120.0        # s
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
      speed: 0.3             # m/s: a head current (the path runs north)
      direction: 3.141592653589793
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
      x: 2.0
      z: 7.0                 # m: 2 m below the path's start (5.03 m at x = 2)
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
      delta_z: 8.0   # m: tuned with the speed policy (docs/remus100.md)
      gamma: 0.15
      U_d: 1.5
      diff_omega: 20.0
      current_gain: 3.0      # speed policy: U_d + 3 c_hat in a following current (docs/remus100.md)
      current_omega: 0.5     # rad/s, its current estimate's bandwidth
      s0: 2.0
      command_filter: auto   # auto (on for law robust) | on | off; docs/robust_law.md
      cf_omega: 10.0  # rad/s
      cf_q_max: 0.3          # rad/s
      cf_rate_max: 0.2  # rad/s^2: the stern planes' authority
    controller:
      law: robust            # smc | fsmc | smc_bl | robust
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
      sigma_gain: 3.0  # 1/s^2, robust only (smc/fsmc use 1/gamma)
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
