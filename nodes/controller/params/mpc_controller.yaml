# folla_controller (/mpc_controller) parameters, with their defaults (ControllerParams::default).
# Units and thesis symbols: nodes/controller/src/params.rs.
mpc_controller:
  ros__parameters:
    tau: 0.2
    horizon: 20
    epsilon: 0.25
    v_max: 0.6
    a_max: 0.3
    q: 1.0
    r: 1.0
    s: 9.67
    track_reference_velocity: true
    s_p: 1.0e9
    s_a: 1.0e3
    a_sl_max: 0.3
    epsilon_max: 1.0
    replan_cooldown: 2.0
    goal_tolerance: 0.15
    odom_timeout: 0.5
    personal_space_gain: 3.0
    personal_space_front_ratio: 1.5
    personal_space_floor: 0.45
    proximity_margin: 0.3
    max_pedestrians: 20
    wall_radius: 1.2
    wall_constraints_per_step: 3
    wall_sectors: 8
    map_occupied_threshold: 50
    slack_active_threshold: 1.0e-4
    solution_tolerance: 1.0e-3
    max_iterations: 100
    wheel_radius: 0.17
    wheel_separation: 0.56
    wheelchair_radius: 0.45
    stamped_cmd_vel: false
    global_frame: map
