# folla_controller (node /mpc_controller) parameters, with their defaults
# (ControllerParams::default in nodes/controller/src/params.rs, which documents each one;
# a test loads this file and checks it equals the defaults).
# Each line: unit, default, valid range, thesis source.
mpc_controller:
  ros__parameters:
    tau: 0.2                        # s; sampling time τ; (0.01, 1]; eq. 4.8, 6.9
    horizon: 20                     # steps; prediction horizon N; [2, 60]; eq. 5.20, 6.9
    epsilon: 0.25                   # m; offset ε of point P ahead of the axle; (0.01, 2]; eq. 4.3
    v_max: 0.6                      # m/s; wheel limits ω̄_M = v_max/R; (0, 5]; eq. 5.35
    a_max: 0.3                      # m/s²; Δv_max = a_max τ, also braking deceleration; (0, 5]; eq. 5.51 (THESIS-NOTES), 6.10
    q: 1.0                          # state weight, Q = q I; (0, 1e6]; eq. 5.16, 6.2
    r: 1.0                          # input weight, R = r I; (0, 1e6]; eq. 5.16, 6.2
    s: 9.67                         # terminal weight, S = s I; (0, 1e6]; eq. 5.16, 6.3, 6.7
    track_reference_velocity: true  # bool; penalise ‖u − u_ref‖²_R instead of ‖u‖²_R; deviation from eq. 5.16
    s_p: 1.0e9                      # personal-space slack weight s_p; (0, 1e12]; eq. 5.69, 6.13
    s_c: 1.0e12                     # 1/m; linear weight of the virtual-box slack σ (soft r_c), 0 = hard (thesis); [0, 1e15]; deviation
    s_w: 0.0                        # 1/m; linear weight of the wall-row slack σ (soft walls, e.g. 1e12), 0 = hard (default until Clarabel converges there); [0, 1e15]; beyond the thesis
    s_a: 1.0e3                      # acceleration slack weight s_a; (0, 1e12]; eq. 5.69, 6.13
    a_sl_max: 0.3                   # m/s²; extra acceleration of the slacks, Δv_sl,max = a_sl_max τ; [0, 5]; eq. 5.74–5.75
    epsilon_max: 1.0                # m; tracking error ε_max that triggers /replan; (0, 100]; ch. 2, 6.3
    replan_cooldown: 2.0            # s; least time between two replan requests; [0, 600]
    replan_timeout: 5.0             # s; unanswered /replan call counts as failed (node only); (0, 600]
    goal_tolerance: 0.15            # m; distance of P from the last trajectory point for "goal reached"; (0, 10]
    odom_timeout: 0.5               # s; odometry older than this → braking; (0, 10]
    personal_space_gain: 3.0        # s; σ_x = gain · |v_rel|; [0, 20]; eq. 4.16
    personal_space_front_ratio: 1.5 # σ_y / σ_x in front of a moving pedestrian; [1, 10]; eq. 4.17
    personal_space_floor: 0.45      # m; floor of σ_x (Hall's intimate distance); [0, 5]; THESIS-NOTES
    proximity_margin: 0.3           # m; half-plane also outside the cone within r_c + margin, 0 = thesis; [0, 5]; deviation
    max_pedestrians: 20             # count; most pedestrians constrained (nearest); [0, 64]
    wall_radius: 1.2                # m; occupied cells within this of predicted C give wall half-planes, 0 disables; [0, 10]; beyond the thesis
    wall_constraints_per_step: 3    # count; wall half-planes per horizon step; [0, 16]; beyond the thesis
    wall_sectors: 8                 # count; angular sectors, one wall half-plane each at most; [1, 64]; beyond the thesis
    wall_margin: 0.05               # m; wall planes stand this far beyond contact while C is outside; [0, 1]; beyond the thesis
    wall_approach: 0.05             # m; inside the margin C may be planned this much closer (never into contact); [0, 1]; beyond the thesis
    map_occupied_threshold: 50      # occupancy (0..100) from which a cell is occupied; [1, 100]
    slack_active_threshold: 1.0e-4  # slack above this marks the solution Relaxed; (0, 1]
    solution_tolerance: 1.0e-3      # largest row violation accepted in a returned solution; (0, 1]
    max_iterations: 100             # interior-point iteration limit (Clarabel); [5, 1000]
    wheel_radius: 0.17              # m; drive wheel radius R; (0, 2]; eq. 5.31, THESIS-NOTES
    wheel_separation: 0.56          # m; wheel separation d; (0, 5]; eq. 5.31, THESIS-NOTES
    wheelchair_radius: 0.45         # m; radius of the circle enclosing the wheelchair; (0, 5]; section 4.2.2
    stamped_cmd_vel: false          # bool; publish TwistStamped instead of Twist on /cmd_vel (node only)
    global_frame: map               # frame of planning and control (node only)
