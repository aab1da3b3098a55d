# Survey dive profile (issue 12): from 5 m, dive at 14 deg to a 20 m survey leg of 100 m,
# climb to 14 m for a second leg, surface to 5 m. Straight legs joined by 20 m arcs; the run
# ends when the virtual target reaches the last waypoint (status "done: mission complete").
#   scripts/run_nodes.sh --config examples/missions/survey_dive.yaml
#   .venv/bin/auv-offline --config examples/missions/survey_dive.yaml --compare
#   scripts/run_study.sh --config examples/missions/survey_dive.yaml
# Everything but scenario, initial, path.type, path.waypoints and guidance.s0 is the paper's.
/**:
  ros__parameters:
    use_sim_time: true
    scenario:
      duration: 240.0        # s
      t_ss: 30.0             # s, steady-state window start for the metrics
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
    plant:                   # true coefficients, Table 3
      model: paper           # equations of motion: paper (eqs. 1, 3, 31)
      m11: 1116.0
      m22: 2133.0
      m33: 4061.0
      d11: 25.5
      d22: 138.0
      d33: 490.0
      du2: 0.0
      du3: 0.0
      dw2: 920.1
      dw3: 750.0
      dq2: 0.0
      dq3: 0.0
      B: 10690.9
      l_cb: 0.0065
    nominal:                 # modelled coefficients; unlisted ones = true values
      m11: 892.8
      m22: 1706.4
      m33: 3654.9
      d11: 22.95
      d22: 138.0
      d33: 340.0
      du2: 0.0
      du3: 0.0
      dw2: 920.1
      dw3: 750.0
      dq2: 0.0
      dq3: 0.0
      B: 10690.9
      l_cb: 0.00455
    disturbance:             # eq. (31): tau_E * (1 + amplitude sin(omega t + phase))
      tau_Ex: -223.2
      tau_Ez: 213.3
      tau_Eq: -406.1
      amplitude: 0.1
      omega: 2.0
      phase: 0.0
    initial:
      x: 0.0
      z: 6.0
      theta: 0.0
      u: 1.5
      w: 0.0
      q: 0.0
    path:
      type: waypoints        # tanh (eq. 30) | line | sine | waypoints (examples/missions/)
      tanh: {z0: 10.0, a: 0.25, s_c: 75.0, width: 15.0}
      line: {x0: 0.0, z0: 10.0, gamma: -0.05}
      sine: {z0: 10.0, amplitude: 2.0, wavelength: 80.0, phase: 0.0}
      waypoints:             # legs joined by arcs of radius [m]; the run ends at the last
        x: [0.0, 20.0, 80.0, 180.0, 210.0, 300.0, 340.0]
        z: [5.0, 5.0, 20.0, 20.0, 14.0, 14.0, 5.0]
        radius: 20.0
    guidance:
      k1: 1.0
      k2: 6.0
      delta_z: 15.0
      gamma: 0.15
      U_d: 2.0
      diff_omega: 20.0
      current_gain: 0.0      # speed policy off (docs/remus100.md, "Speed policy")
      current_omega: 0.5     # rad/s, its current estimate's bandwidth
      s0: 0.0
      command_filter: auto   # auto (on for law robust) | on | off; docs/robust_law.md
      cf_omega: 40.0         # rad/s
      cf_q_max: 0.3          # rad/s
      cf_rate_max: 1.0       # rad/s^2
    controller:
      law: fsmc              # smc | fsmc | smc_bl | robust
      k3: 10.0
      k4: 4.0
      kappa_u: 0.5           # smc gain; fsmc initial kappa_u0
      kappa_q: 0.3
      tau_u_max: 5000.0      # N
      tau_q_max: 10000.0     # N m
      boundary_layer_u: 0.01
      boundary_layer_q: 0.005
      dob_omega_u: 5.0       # rad/s, robust only
      dob_omega_q: 5.0       # rad/s, robust only
      sigma_gain: 1.0        # 1/s^2, robust only (smc/fsmc use 1/gamma)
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
      hull_length: 5.0       # m, drawn hull: volume B/(rho g) = 1.06 m^3 as a cylinder
      hull_diameter: 0.52    # m
