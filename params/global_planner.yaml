# Parameters of the global planner node /global_planner (folla_planner, thesis chapter 3).
# The values here equal folla_planner::PlannerParams::default(); a test
# (nodes/planner/tests/params_file.rs) loads this file into the struct so they cannot drift.
global_planner:
  ros__parameters:
    # Frame of goals, obstacles and /plan (REP-105). String; default "map"; must be "map".
    global_frame: map
    # γ of the shrinking ball r = min(γ (log|V| / |V|)^(1/2), δ) (eq. 3.4, exponent restored
    # as in docs/thesis.md), m. Default 15.0; range (0, 100]. RRTx needs γ > ≈ 13.8 in
    # 10 × 10 m.
    gamma: 15.0
    # δ: largest ball radius and saturation distance of a new sample (eq. 3.4, fig. 3.1), m.
    # Default 1.0; range (0, 10].
    delta: 1.0
    # ε of eq. 3.6: consistency tolerance (g − lmc > ε is inconsistent), m.
    # Default 0.01; range [0, 1].
    consistency_epsilon: 0.01
    # ε of the controller (section 4.1): plans are made for point P = C + ε (cos θ, sin θ),
    # the point the MPC tracks; keep equal to /mpc_controller's epsilon, m.
    # Default 0.25; range [0, 2].
    epsilon: 0.25
    # Pedestrian prediction window (section 3.1.3, constant velocity), s.
    # Default 3.0; range [0, 30].
    prediction_horizon: 3.0
    # Floor on d_pr in eq. 3.9 d ← d (1 + 1/d_pr), m. Default 0.1; range (0, 10].
    d_pr_min: 0.1
    # Cruise speed of the trapezoidal velocity profile (section 3.2), m/s.
    # Default 0.5; range (0, 2].
    cruise_speed: 0.5
    # Acceleration / deceleration limit of the profile (section 3.2), m/s².
    # Default 0.25; range (0, 5].
    acceleration: 0.25
    # τ: sampling period of the published trajectory (section 3.2; the controller's period), s.
    # Default 0.2; range [0.01, 1].
    tau: 0.2
    # RRTx main-loop iterations per background cycle (fig. 3.1), count.
    # Default 500; range [1, 1000000].
    iterations_per_cycle: 500
    # Iterations grown after a new goal before the first /plan (fig. 3.1), count.
    # Default 3000; range [0, 1000000].
    initial_iterations: 3000
    # Most graph nodes background growth adds (update cost grows with nodes: ≈ 40 ms CPU per
    # 10-pedestrian update at 10 000 nodes; 3000 nodes ≈ one per 0.18 m in 10 × 10 m), count.
    # Default 3000; range [2, 1000000].
    max_nodes: 3000
    # Period of the node's background cycle, s of node time: without /obstacles for this long
    # a cycle grows the graph alone (iterations_per_cycle). Default 0.1; range [0.01, 1].
    cycle_period: 0.1
    # When /obstacles repair the graph: deferred (at the next plan, or growth below max_nodes;
    # several messages, one repair) or immediate (at each message, RRTx's updateObstacles).
    # The same plans; deferred: one repair per plan instead of 15 per second. Default deferred.
    obstacle_repair: deferred
    # Which planner answers: rrtx (the thesis) or straight_line (baseline: the trapezoidal
    # profile from point P straight to the goal, obstacles ignored). Default rrtx.
    planner: rrtx
    # Radius of the circle enclosing the wheelchair: static obstacles are inflated by it and
    # pedestrians' virtual boxes enlarged by it (section 3.1.3), m. Default 0.45; range [0, 2].
    wheelchair_radius: 0.45
    # /map cells with occupancy ≥ this are obstacles. Default 50; range [0, 100].
    occupied_threshold: 50
    # Whether unknown /map cells (−1) are obstacles. Bool; default true.
    unknown_is_occupied: true
    # Radius within which the wheelchair's position is joined to the tree on a replan
    # (updateRobot, fig. 3.10; at least the current ball radius), m. Default 1.0; range (0, 10].
    join_radius: 1.0
    # A goal inside a static obstacle inflated by the wheelchair radius is moved to the nearest
    # point the wheelchair fits within this distance, with a warning naming both points (as
    # Nav2's planners do); beyond it the goal is refused. 0 refuses every such goal, m.
    # Default 0.5; range [0, 5].
    goal_tolerance: 0.5
    # navigate_to_pose succeeds when the chair's centre is within this distance of the goal
    # (keep equal to /mpc_controller's xy_goal_tolerance), m. Default 0.25; range (0, 5].
    xy_goal_tolerance: 0.25
    # A navigate_to_pose goal not reached after this long is aborted (timeout) and the chair
    # held, s. Default 600.0; range (0, 86400].
    navigation_timeout: 600.0
    # A navigate_to_pose goal with no path found this long after it was accepted is aborted
    # (no path) and the chair held, s. Default 10.0; range (0, 3600].
    no_path_timeout: 10.0
    # Wall clearance cost (Nav2's inflation shape): an edge costs 1 + w per metre at the
    # wheelchair radius from a wall, w = wall_cost_weight · exp(−k (d − wheelchair_radius)),
    # 0 from wall_inflation_radius on; it never rules an edge out. 0 turns it off.
    # Dimensionless; default 1.0; range [0, 100].
    wall_cost_weight: 1.0
    # k of the clearance cost's decay (Nav2's cost_scaling_factor), 1/m. Default 3.0;
    # range (0, 100].
    wall_cost_scaling_factor: 3.0
    # Distance from a wall beyond which the clearance cost is 0 (Nav2's inflation_radius), m.
    # At or below wheelchair_radius the cost is off. Default 1.2; range [0, 10].
    wall_inflation_radius: 1.2
    # Side hysteresis: a replan passing a pedestrian on the other side than the current route
    # is taken only when its cost × (1 + margin) is below the best way on the current side
    # (or that side is blocked). 0: always the cheapest (the thesis). Default 0.2; range [0, 10].
    side_switch_margin: 0.2
    # A pedestrian counts for the side when a route passes within this of the segment from
    # their position to their predicted position, m. Default 1.5; range [0, 20].
    side_distance: 1.5
    # Seed of the sampler (ChaCha8): same seed and inputs give the same graph. Default 1.
    seed: 1
    # Publish every handled input on ~/inputs (folla_msgs/InputRecord) for replay. Bool;
    # default false (run_scenario sets it when it records).
    record_inputs: false
