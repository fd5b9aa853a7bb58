//! The `navigate_to_pose` action in the planner node's core, without DDS: goal acceptance,
//! feedback, success, cancel (the chair held, canceled once stopped), preemption, a refused
//! goal, no path, the timeout, `/goal_pose` aborting a running goal, and the protocol's
//! answers to unknown goals.

use folla_msgs::action_msgs::{CancelGoalRequest, CancelGoalResponse, GoalInfo, GoalStatus};
use folla_msgs::nav2_msgs::{
    NavigateToPoseFeedback, NavigateToPoseGetResultRequest, NavigateToPoseGetResultResponse,
    NavigateToPoseGoal, NavigateToPoseResult, NavigateToPoseSendGoalRequest,
};
use folla_msgs::nav_msgs::{OccupancyGrid, Path};
use folla_msgs::unique_identifier_msgs::UUID;
use folla_msgs::Time;
use folla_planner::navigator::distance_remaining;
use folla_planner::{PlannerInput as I, PlannerNode, PlannerOutput as O, PlannerParams};
use folla_ros::convert;
use folla_types::{GridMap, Polygon, Pose2, Twist2, Vec2, World};

fn t(s: f64) -> Option<Time> {
    Some(Time::from_seconds(s))
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Polygon {
    Polygon::new(vec![
        Vec2::new(x0, y0),
        Vec2::new(x1, y0),
        Vec2::new(x1, y1),
        Vec2::new(x0, y1),
    ])
}

/// A 10 × 10 m room with a walled-in pocket around (8, 8) (free inside, no way in).
fn room() -> OccupancyGrid {
    let walls = vec![
        rect(6.9, 6.9, 9.1, 7.0),
        rect(6.9, 9.0, 9.1, 9.1),
        rect(6.9, 6.9, 7.0, 9.1),
        rect(9.0, 6.9, 9.1, 9.1),
    ];
    let world = World::new([0.0, 0.0, 10.0, 10.0], walls).expect("world");
    let grid = GridMap::from_world(&world, 0.05).expect("grid");
    convert::occupancy::occupancy_grid(Time::default(), "map", &grid)
}

fn id(n: u8) -> UUID {
    UUID { uuid: [n; 16] }
}

fn send_goal(call_id: u64, n: u8, x: f64, y: f64) -> I {
    I::NavigateGoal {
        call_id,
        request: NavigateToPoseSendGoalRequest {
            goal_id: id(n),
            goal: NavigateToPoseGoal {
                pose: convert::goal::goal_pose(Time::default(), "map", Vec2::new(x, y), None),
                behavior_tree: String::new(),
            },
        },
    }
}

fn get_result(call_id: u64, n: u8) -> I {
    I::NavigateResult {
        call_id,
        request: NavigateToPoseGetResultRequest { goal_id: id(n) },
    }
}

fn cancel(call_id: u64, goal_id: UUID) -> I {
    I::NavigateCancel {
        call_id,
        request: CancelGoalRequest {
            goal_info: GoalInfo {
                goal_id,
                stamp: Time::default(),
            },
        },
    }
}

/// The chair at (x, y) facing +x, moving at `v`.
fn chair(node: &mut PlannerNode, now: f64, x: f64, y: f64, v: f64) {
    let p = Pose2::new(x, y, 0.0);
    node.handle(
        t(now),
        I::Tf(convert::tf::tf_message(
            Time::from_seconds(now),
            [("odom", "base_link", &p)],
        )),
    );
    let odom = convert::odometry::odometry(Time::from_seconds(now), &p, &Twist2::new(v, 0.0));
    node.handle(t(now), I::Odom(Box::new(odom)));
}

fn ready() -> PlannerNode {
    let mut node = PlannerNode::new(PlannerParams::default());
    node.handle(t(0.0), I::Map(room()));
    let id = Pose2::new(0.0, 0.0, 0.0);
    node.handle(
        t(0.0),
        I::TfStatic(convert::tf::tf_message(
            Time::default(),
            [("map", "odom", &id)],
        )),
    );
    chair(&mut node, 0.0, 1.0, 1.0, 0.0);
    node
}

fn results(out: &[O]) -> Vec<(u64, NavigateToPoseGetResultResponse)> {
    out.iter()
        .filter_map(|o| match o {
            O::NavigateResultResponse { call_id, response } => Some((*call_id, response.clone())),
            _ => None,
        })
        .collect()
}

fn feedbacks(out: &[O]) -> Vec<NavigateToPoseFeedback> {
    out.iter()
        .filter_map(|o| match o {
            O::NavigateFeedback(m) => Some(m.feedback.clone()),
            _ => None,
        })
        .collect()
}

fn plans(out: &[O]) -> Vec<Path> {
    out.iter()
        .filter_map(|o| match o {
            O::Plan(p) => Some(p.clone()),
            _ => None,
        })
        .collect()
}

/// The last status array's (goal byte, status) pairs.
fn last_status(out: &[O]) -> Option<Vec<(u8, i8)>> {
    out.iter().rev().find_map(|o| match o {
        O::NavigateStatus(s) => Some(
            s.status_list
                .iter()
                .map(|g| (g.goal_info.goal_id.uuid[0], g.status))
                .collect(),
        ),
        _ => None,
    })
}

fn error_msg(r: &NavigateToPoseResult) -> &str {
    r.error_msg()
}

#[test]
fn a_goal_is_accepted_gives_feedback_and_succeeds_at_the_goal() {
    let mut node = ready();
    let out = node.handle(t(1.0), send_goal(1, 1, 5.0, 1.0));
    let accepted = out.iter().find_map(|o| match o {
        O::NavigateGoalResponse {
            call_id: 1,
            response,
        } => Some(*response),
        _ => None,
    });
    assert!(accepted.is_some_and(|r| r.accepted && r.stamp == Time::from_seconds(1.0)));
    assert_eq!(
        last_status(&out),
        Some(vec![(1, GoalStatus::STATUS_EXECUTING)])
    );
    let plan = plans(&out);
    assert_eq!(plan.len(), 1, "the goal is planned at once");
    let end = plan[0].poses.last().unwrap().header.stamp.as_seconds();
    assert!(
        results(&node.handle(t(1.0), get_result(2, 1))).is_empty(),
        "waits for the end"
    );

    // Feedback at 4 Hz of node time while the chair drives along.
    let mut fb = Vec::new();
    let mut now = 1.0;
    while now < 3.0 {
        now += 0.1;
        chair(&mut node, now, 1.0 + 0.5 * (now - 1.0), 1.0, 0.5);
        fb.extend(feedbacks(&node.handle(t(now), I::Tick)));
    }
    assert!((7..=9).contains(&fb.len()), "{} feedbacks in 2 s", fb.len());
    let last = fb.last().unwrap();
    let x = last.current_pose.pose.position.x;
    assert!((x - 2.0).abs() < 0.06, "current_pose x {x}");
    let nav_t = last.navigation_time.sec as f64 + last.navigation_time.nanosec as f64 * 1e-9;
    assert!((1.8..=2.0).contains(&nav_t), "navigation_time {nav_t}");
    let remaining = last.estimated_time_remaining.sec as f64
        + last.estimated_time_remaining.nanosec as f64 * 1e-9;
    let now_fb = 1.0 + nav_t;
    assert!(
        (remaining - (end - now_fb)).abs() < 1e-3,
        "{remaining} vs {}",
        end - now_fb
    );
    // From C at x ≈ 1.95 to (5, 1) along the plan: at least the straight 3.05 m, less than
    // the whole plan (it starts at P, ε ahead of C at x = 1, and bends away from the wall).
    let length: f64 = plan[0]
        .poses
        .windows(2)
        .map(|w| {
            let (a, b) = (&w[0].pose.position, &w[1].pose.position);
            (b.x - a.x).hypot(b.y - a.y)
        })
        .sum();
    let d = f64::from(last.distance_remaining);
    assert!(d >= 3.0 && d < length - 0.3, "{d} of a {length} m plan");
    assert_eq!(last.number_of_recoveries, 0);

    // A replan counts as a recovery.
    node.handle(
        t(3.1),
        I::Replan {
            call_id: 3,
            request: folla_msgs::folla_msgs::ReplanRequest {
                reason: "tracking_error".into(),
                tracking_error: 1.2,
            },
        },
    );
    chair(&mut node, 3.5, 2.2, 1.0, 0.5);
    let fb = feedbacks(&node.handle(t(3.5), I::Tick));
    assert_eq!(fb[0].number_of_recoveries, 1);

    // C within xy_goal_tolerance (0.25 m): succeeded, the waiting get_result answered.
    chair(&mut node, 9.0, 4.8, 1.0, 0.1);
    let out = node.handle(t(9.0), I::Tick);
    let r = results(&out);
    assert_eq!(r.len(), 1);
    assert_eq!(r[0].0, 2);
    assert_eq!(r[0].1.status, GoalStatus::STATUS_SUCCEEDED);
    assert_eq!(r[0].1.result.error_code(), NavigateToPoseResult::NONE);
    assert_eq!(
        last_status(&out),
        Some(vec![(1, GoalStatus::STATUS_SUCCEEDED)])
    );
    assert!(plans(&out).is_empty(), "no hold after a success");
    // A late get_result is answered from the kept results.
    let r = results(&node.handle(t(9.5), get_result(4, 1)));
    assert_eq!(r[0].1.status, GoalStatus::STATUS_SUCCEEDED);
}

#[test]
fn cancel_holds_the_chair_and_ends_canceled_once_it_stopped() {
    let mut node = ready();
    node.handle(t(1.0), send_goal(1, 1, 8.0, 3.0));
    node.handle(t(1.0), get_result(2, 1));
    chair(&mut node, 3.0, 2.0, 1.0, 0.5);
    let out = node.handle(t(3.0), cancel(3, id(1)));
    let resp = out.iter().find_map(|o| match o {
        O::NavigateCancelResponse {
            call_id: 3,
            response,
        } => Some(response.clone()),
        _ => None,
    });
    let resp = resp.expect("cancel answered");
    assert_eq!(resp.return_code, CancelGoalResponse::ERROR_NONE);
    assert_eq!(resp.goals_canceling.len(), 1);
    assert_eq!(resp.goals_canceling[0].goal_id, id(1));
    assert_eq!(
        last_status(&out),
        Some(vec![(1, GoalStatus::STATUS_CANCELING)])
    );
    // The stop plan: one pose where C stops braking at 0.25 m/s² from 0.5 m/s (0.5 m ahead).
    let hold = plans(&out);
    assert_eq!(hold.len(), 1);
    assert_eq!(hold[0].poses.len(), 1);
    let p = &hold[0].poses[0].pose.position;
    assert!(
        (p.x - 2.5).abs() < 1e-9 && (p.y - 1.0).abs() < 1e-9,
        "{p:?}"
    );
    assert_eq!(hold[0].poses[0].header.stamp, Time::from_seconds(3.0));
    // While held, /replan fails and no plan is made.
    let out = node.handle(
        t(3.2),
        I::Replan {
            call_id: 4,
            request: Default::default(),
        },
    );
    let rep = out.iter().find_map(|o| match o {
        O::ReplanResponse { response, .. } => Some(response.clone()),
        _ => None,
    });
    assert!(rep.is_some_and(|r| !r.success && r.message.contains("held")));
    assert!(plans(&out).is_empty());
    // Still moving: canceling; stopped: canceled, with the reason.
    chair(&mut node, 3.5, 2.3, 1.0, 0.3);
    assert!(results(&node.handle(t(3.5), I::Tick)).is_empty());
    chair(&mut node, 5.0, 2.5, 1.0, 0.0);
    let out = node.handle(t(5.0), I::Tick);
    let r = results(&out);
    assert_eq!(r.len(), 1);
    assert_eq!(r[0].1.status, GoalStatus::STATUS_CANCELED);
    assert!(error_msg(&r[0].1.result).contains("stopped at (2.50, 1.00)"));
    assert_eq!(
        last_status(&out),
        Some(vec![(1, GoalStatus::STATUS_CANCELED)])
    );
    // Cancelling it again: terminated; an unknown id: unknown; nothing running: rejected.
    let code = |out: &[O]| {
        out.iter().find_map(|o| match o {
            O::NavigateCancelResponse { response, .. } => Some(response.return_code),
            _ => None,
        })
    };
    let out = node.handle(t(5.1), cancel(5, id(1)));
    assert_eq!(code(&out), Some(CancelGoalResponse::ERROR_GOAL_TERMINATED));
    let out = node.handle(t(5.1), cancel(6, id(9)));
    assert_eq!(code(&out), Some(CancelGoalResponse::ERROR_UNKNOWN_GOAL_ID));
    let out = node.handle(t(5.1), cancel(7, UUID::ZERO));
    assert_eq!(code(&out), Some(CancelGoalResponse::ERROR_REJECTED));
    // A new goal plans again.
    let out = node.handle(t(6.0), send_goal(8, 2, 5.0, 5.0));
    assert_eq!(plans(&out).len(), 1);
}

#[test]
fn cancel_all_goals_with_a_zero_id_and_stamp() {
    let mut node = ready();
    node.handle(t(1.0), send_goal(1, 1, 8.0, 3.0));
    let out = node.handle(t(2.0), cancel(2, UUID::ZERO));
    assert_eq!(
        last_status(&out),
        Some(vec![(1, GoalStatus::STATUS_CANCELING)])
    );
}

#[test]
fn a_new_goal_preempts_the_running_one_which_ends_aborted() {
    let mut node = ready();
    node.handle(t(1.0), send_goal(1, 1, 8.0, 3.0));
    node.handle(t(1.0), get_result(2, 1));
    let out = node.handle(t(2.0), send_goal(3, 2, 5.0, 5.0));
    let r = results(&out);
    assert_eq!(r.len(), 1);
    assert_eq!(r[0].0, 2);
    assert_eq!(r[0].1.status, GoalStatus::STATUS_ABORTED);
    assert!(error_msg(&r[0].1.result).contains("preempted"));
    assert_eq!(
        last_status(&out),
        Some(vec![
            (2, GoalStatus::STATUS_EXECUTING),
            (1, GoalStatus::STATUS_ABORTED)
        ])
    );
    // The new goal is planned (no hold in between).
    let p = plans(&out);
    assert_eq!(p.len(), 1);
    let last = &p[0].poses.last().unwrap().pose.position;
    assert!((last.x - 5.0).abs() < 1e-6 && (last.y - 5.0).abs() < 1e-6);
}

#[test]
fn a_goal_on_goal_pose_aborts_the_running_action() {
    let mut node = ready();
    node.handle(t(1.0), send_goal(1, 1, 8.0, 3.0));
    node.handle(t(1.0), get_result(2, 1));
    let goal = convert::goal::goal_pose(Time::default(), "map", Vec2::new(4.0, 4.0), None);
    let out = node.handle(t(2.0), I::Goal(goal));
    let r = results(&out);
    assert_eq!(r[0].1.status, GoalStatus::STATUS_ABORTED);
    assert!(error_msg(&r[0].1.result).contains("/goal_pose"));
    let p = plans(&out);
    assert_eq!(p.len(), 1, "the /goal_pose goal is planned, no hold: {p:?}");
    assert!(p[0].poses.len() > 1);
}

#[test]
fn a_refused_goal_is_aborted_at_once_and_the_chair_held() {
    let mut node = ready();
    node.handle(t(1.0), send_goal(1, 1, 8.0, 3.0));
    let out = node.handle(t(2.0), send_goal(2, 2, 20.0, 3.0));
    assert!(out.iter().any(
        |o| matches!(o, O::NavigateGoalResponse { call_id: 2, response } if response.accepted)
    ));
    assert_eq!(
        last_status(&out),
        Some(vec![
            (2, GoalStatus::STATUS_ABORTED),
            (1, GoalStatus::STATUS_ABORTED)
        ])
    );
    let r = results(&node.handle(t(2.0), get_result(3, 2)));
    assert_eq!(r[0].1.status, GoalStatus::STATUS_ABORTED);
    assert_eq!(r[0].1.result.error_code(), NavigateToPoseResult::UNKNOWN);
    assert!(
        error_msg(&r[0].1.result).contains("refused"),
        "{:?}",
        r[0].1.result
    );
    let hold = plans(&out);
    assert_eq!(hold.len(), 1);
    assert_eq!(hold[0].poses.len(), 1, "a stop plan");
}

#[test]
fn a_goal_without_a_path_is_aborted_after_no_path_timeout() {
    let mut node = ready();
    node.handle(t(1.0), send_goal(1, 1, 8.0, 8.0));
    node.handle(t(1.0), get_result(2, 1));
    let mut now = 1.0;
    let mut ended = None;
    while now < 15.0 && ended.is_none() {
        now += 0.1;
        let out = node.handle(t(now), I::Tick);
        assert!(
            plans(&out).iter().all(|p| p.poses.len() == 1),
            "no path, no plan"
        );
        ended = results(&out).pop().map(|r| (now, r));
    }
    let (at, r) = ended.expect("aborted");
    assert!((at - 11.0).abs() < 0.15, "aborted at {at} s");
    assert_eq!(r.1.status, GoalStatus::STATUS_ABORTED);
    assert!(
        error_msg(&r.1.result).contains("no path"),
        "{:?}",
        r.1.result
    );
}

#[test]
fn a_goal_not_reached_within_navigation_timeout_is_aborted() {
    let params = PlannerParams {
        navigation_timeout: 5.0,
        ..Default::default()
    };
    let mut node = PlannerNode::new(params);
    node.handle(t(0.0), I::Map(room()));
    let origin = Pose2::new(0.0, 0.0, 0.0);
    node.handle(
        t(0.0),
        I::TfStatic(convert::tf::tf_message(
            Time::default(),
            [("map", "odom", &origin)],
        )),
    );
    chair(&mut node, 0.0, 1.0, 1.0, 0.0);
    node.handle(t(1.0), send_goal(1, 1, 5.0, 1.0));
    node.handle(t(1.0), get_result(2, 1));
    let mut now = 1.0;
    let mut ended = None;
    while now < 8.0 && ended.is_none() {
        now += 0.1;
        ended = results(&node.handle(t(now), I::Tick))
            .pop()
            .map(|r| (now, r));
    }
    let (at, r) = ended.expect("aborted");
    assert!((at - 6.0).abs() < 0.15, "aborted at {at} s");
    assert_eq!(r.1.status, GoalStatus::STATUS_ABORTED);
    assert_eq!(r.1.result.error_code(), NavigateToPoseResult::TIMEOUT);
    assert!(error_msg(&r.1.result).contains("timeout"));
}

#[test]
fn get_result_of_an_unknown_goal_is_status_unknown() {
    let mut node = ready();
    let r = results(&node.handle(t(1.0), get_result(1, 7)));
    assert_eq!(r[0].1.status, GoalStatus::STATUS_UNKNOWN);
}

#[test]
fn distance_remaining_runs_from_the_nearest_plan_point_along_the_plan() {
    let plan = [
        (Vec2::new(0.0, 0.0), 0.0),
        (Vec2::new(1.0, 0.0), 1.0),
        (Vec2::new(1.0, 2.0), 3.0),
    ];
    let d = distance_remaining(Vec2::new(1.0, 0.5), &plan, Vec2::new(1.0, 2.0));
    assert!((d - 2.5).abs() < 1e-12, "{d}");
    let d = distance_remaining(Vec2::new(0.0, 1.0), &[], Vec2::new(3.0, 5.0));
    assert!((d - 5.0).abs() < 1e-12);
}

#[test]
fn action_inputs_survive_the_input_record() {
    use folla_ros::input_record::RecordedInput;
    for input in [
        send_goal(1, 1, 5.0, 1.0),
        get_result(2, 1),
        cancel(3, id(1)),
    ] {
        let back = I::from_payload(&input.payload().unwrap()).unwrap();
        assert_eq!(back, input);
    }
}
