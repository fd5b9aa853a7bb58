//! [`Navigator`]: the `navigate_to_pose` action's goals (Nav2's `nav2_msgs/action/NavigateToPose`),
//! sans IO.
//!
//! The planner node serves the action: it holds the goal, the plan and the chair's pose, so a
//! separate navigator would duplicate all three. The node core ([`crate::PlannerNode`]) hands
//! the action's requests (send_goal, cancel_goal, get_result) to this state machine and asks
//! it each cycle whether the running goal has ended; the state machine answers with what the
//! action server sends (responses, feedback, the status array) and with what the node must
//! do ([`Effect`]): hold the chair, or nothing.
//!
//! One goal runs at a time. A new goal preempts the running one, which ends aborted (as Nav2's
//! bt_navigator does); a `/goal_pose` aborts it too. The running goal
//! - succeeds when the chair's centre C is within `xy_goal_tolerance` of the goal (the
//!   controller's arrival criterion);
//! - is aborted when the planner refused it, when no path was found within `no_path_timeout`,
//!   or when it ran longer than `navigation_timeout` — and the chair is held;
//! - on a cancel request goes to CANCELING, the chair is held (it brakes within a_max), and
//!   ends CANCELED once the chair has stopped.
//!
//! Results of ended goals are kept (the last [`KEPT_RESULTS`]) for late `get_result` calls;
//! a `get_result` for the running goal is answered when it ends.

use std::collections::VecDeque;

use folla_msgs::action_msgs::{
    CancelGoalRequest, CancelGoalResponse, GoalInfo, GoalStatus, GoalStatusArray,
};
use folla_msgs::builtin_interfaces::Duration;
use folla_msgs::geometry_msgs::PoseStamped;
use folla_msgs::nav2_msgs::{
    NavigateToPoseFeedback, NavigateToPoseGetResultResponse, NavigateToPoseResult,
};
use folla_msgs::unique_identifier_msgs::UUID;
use folla_msgs::Time;
use folla_types::{Pose2, Vec2};

/// Ended goals whose result is kept for a late `get_result`.
pub const KEPT_RESULTS: usize = 8;
/// Below this forward speed the chair counts as stopped (a canceled goal ends), m/s.
pub const STOPPED_SPEED: f64 = 0.05;
/// A canceled goal ends no sooner than this after the cancel, s.
pub const CANCEL_SETTLE: f64 = 0.5;
/// A canceled goal ends after this long even if the chair never reports a stop, s.
pub const CANCEL_STOP_TIMEOUT: f64 = 15.0;

/// The navigator's parameters (from the planner's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavigatorParams {
    /// Success: C within this distance of the goal, m.
    pub xy_goal_tolerance: f64,
    /// A goal running longer than this is aborted, s.
    pub navigation_timeout: f64,
    /// A goal with no plan for this long after acceptance is aborted, s.
    pub no_path_timeout: f64,
    /// Period of the feedback, s of node time.
    pub feedback_period: f64,
}

/// How a goal ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ending {
    Succeeded,
    Aborted,
    Canceled,
}

impl Ending {
    /// The `action_msgs/GoalStatus` code.
    pub fn status(self) -> i8 {
        match self {
            Ending::Succeeded => GoalStatus::STATUS_SUCCEEDED,
            Ending::Aborted => GoalStatus::STATUS_ABORTED,
            Ending::Canceled => GoalStatus::STATUS_CANCELED,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Ending::Succeeded => "succeeded",
            Ending::Aborted => "aborted",
            Ending::Canceled => "canceled",
        }
    }
}

/// What the action server sends.
#[derive(Debug, Clone, PartialEq)]
pub enum ActionReply {
    /// The answer to get_result call `call_id`.
    Result {
        call_id: u64,
        response: NavigateToPoseGetResultResponse,
    },
    /// Feedback of the running goal.
    Feedback {
        goal_id: UUID,
        feedback: NavigateToPoseFeedback,
    },
    /// The status of every known goal (publish on `…/_action/status`).
    Status(GoalStatusArray),
}

/// What the node must do besides sending replies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effect {
    None,
    /// Stop the chair where it is and stop pursuing the goal.
    Hold,
}

/// What the node knows at a cycle: the chair and the plan.
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    /// Node time, s.
    pub t: f64,
    /// The chair's pose in `map` (C and heading), when tf has it.
    pub pose: Option<Pose2>,
    /// The chair's forward speed, m/s (magnitude).
    pub speed: f64,
    /// The last plan published for the goal: its positions and stamps, s.
    pub plan: &'a [(Vec2, f64)],
    /// Replans answered by the planner since the node started.
    pub replans: u64,
    /// Whether a plan has been made for the running goal.
    pub planned: bool,
    /// Why no plan was made yet, when the planner said.
    pub no_plan_reason: Option<&'a str>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Executing,
    /// Since this node time, s.
    Canceling(f64),
}

#[derive(Debug, Clone)]
struct Running {
    info: GoalInfo,
    goal: Vec2,
    accepted_t: f64,
    replans_at_start: u64,
    phase: Phase,
}

#[derive(Debug, Clone)]
struct Ended {
    info: GoalInfo,
    status: i8,
    result: NavigateToPoseResult,
}

/// The action's goals; see the module documentation.
#[derive(Debug)]
pub struct Navigator {
    params: NavigatorParams,
    running: Option<Running>,
    ended: VecDeque<Ended>,
    /// get_result calls waiting for the running goal to end: (call id, goal id).
    waiting: Vec<(u64, UUID)>,
    next_feedback: f64,
}

impl Navigator {
    pub fn new(params: NavigatorParams) -> Self {
        Self {
            params,
            running: None,
            ended: VecDeque::new(),
            waiting: Vec::new(),
            next_feedback: f64::NEG_INFINITY,
        }
    }

    /// The running goal's id, if any.
    pub fn running(&self) -> Option<UUID> {
        self.running.as_ref().map(|r| r.info.goal_id)
    }

    /// Whether a goal id is the running goal's or an ended one's.
    pub fn knows(&self, id: &UUID) -> bool {
        self.running() == Some(*id) || self.ended.iter().any(|e| e.info.goal_id == *id)
    }

    /// Starts goal `id` towards `goal` at node time `now` (`replans` as in [`Progress`]); a
    /// goal still running ends aborted first (preempted). Returns the replies.
    pub fn start(&mut self, now: Time, id: UUID, goal: Vec2, replans: u64) -> Vec<ActionReply> {
        let mut out = Vec::new();
        if let Some(old) = self.running() {
            let why = format!("preempted by goal {}", id.hex());
            self.end(
                Ending::Aborted,
                NavigateToPoseResult::UNKNOWN,
                why,
                &mut out,
            );
            debug_assert!(self.running() != Some(old));
        }
        self.running = Some(Running {
            info: GoalInfo {
                goal_id: id,
                stamp: now,
            },
            goal,
            accepted_t: now.as_seconds(),
            replans_at_start: replans,
            phase: Phase::Executing,
        });
        self.next_feedback = f64::NEG_INFINITY;
        out.push(self.status());
        out
    }

    /// Ends the running goal (if any) as aborted with `why`.
    pub fn abort(&mut self, code: u16, why: String) -> Vec<ActionReply> {
        let mut out = Vec::new();
        if self.running.is_some() {
            self.end(Ending::Aborted, code, why, &mut out);
        }
        out
    }

    /// A cancel request at node time `t`: the response, the replies, and [`Effect::Hold`]
    /// when the running goal now cancels.
    pub fn cancel(
        &mut self,
        t: f64,
        request: &CancelGoalRequest,
    ) -> (CancelGoalResponse, Vec<ActionReply>, Effect) {
        let GoalInfo { goal_id, stamp } = request.goal_info;
        let matches = |r: &Running| {
            let by_id = goal_id != UUID::ZERO && r.info.goal_id == goal_id;
            let by_time =
                goal_id == UUID::ZERO && (stamp == Time::default() || r.info.stamp <= stamp);
            // A goal id and a stamp: that goal and every goal accepted up to the stamp.
            let both = goal_id != UUID::ZERO && stamp != Time::default() && r.info.stamp <= stamp;
            by_id || by_time || both
        };
        if let Some(r) = self.running.as_mut().filter(|r| matches(r)) {
            let effect = match r.phase {
                Phase::Executing => {
                    r.phase = Phase::Canceling(t);
                    Effect::Hold
                }
                Phase::Canceling(_) => Effect::None,
            };
            let response = CancelGoalResponse {
                return_code: CancelGoalResponse::ERROR_NONE,
                goals_canceling: vec![r.info],
            };
            return (response, vec![self.status()], effect);
        }
        let code = if goal_id == UUID::ZERO {
            CancelGoalResponse::ERROR_REJECTED
        } else if self.knows(&goal_id) {
            CancelGoalResponse::ERROR_GOAL_TERMINATED
        } else {
            CancelGoalResponse::ERROR_UNKNOWN_GOAL_ID
        };
        let response = CancelGoalResponse {
            return_code: code,
            goals_canceling: Vec::new(),
        };
        (response, Vec::new(), Effect::None)
    }

    /// A get_result call: answered now for an ended (or unknown) goal, later for the
    /// running one.
    pub fn get_result(&mut self, call_id: u64, id: UUID) -> Vec<ActionReply> {
        if self.running() == Some(id) {
            self.waiting.push((call_id, id));
            return Vec::new();
        }
        let response = match self.ended.iter().find(|e| e.info.goal_id == id) {
            Some(e) => NavigateToPoseGetResultResponse {
                status: e.status,
                result: e.result.clone(),
            },
            // rclcpp answers an unknown goal with STATUS_UNKNOWN and an empty result.
            None => NavigateToPoseGetResultResponse {
                status: GoalStatus::STATUS_UNKNOWN,
                result: NavigateToPoseResult::default(),
            },
        };
        vec![ActionReply::Result { call_id, response }]
    }

    /// One cycle: ends the running goal when it succeeded, timed out, found no path or
    /// finished canceling, and sends feedback when due. Returns the replies, the effect and,
    /// when a goal ended, how and why (for the node's log).
    pub fn cycle(&mut self, now: Time, p: &Progress) -> Cycle {
        let mut out = Vec::new();
        let Some(r) = self.running.clone() else {
            return Cycle::default();
        };
        let ending = match r.phase {
            Phase::Executing => self.check_executing(&r, p),
            Phase::Canceling(since) => {
                // Odometry from before the cancel says nothing of the braking: wait a moment.
                let stopped = p.speed <= STOPPED_SPEED && p.t - since >= CANCEL_SETTLE;
                (stopped || p.t - since >= CANCEL_STOP_TIMEOUT).then(|| {
                    let at = p
                        .pose
                        .map(|q| format!(" at ({:.2}, {:.2})", q.x, q.y))
                        .unwrap_or_default();
                    let how = if stopped {
                        "stopped"
                    } else {
                        "not reported stopped"
                    };
                    (
                        Ending::Canceled,
                        NavigateToPoseResult::NONE,
                        format!("canceled: the chair braked and {how}{at}"),
                        Effect::None,
                    )
                })
            }
        };
        match ending {
            Some((how, code, why, effect)) => {
                self.end(how, code, why.clone(), &mut out);
                Cycle {
                    replies: out,
                    effect,
                    ended: Some((how, why)),
                }
            }
            None => {
                if p.t >= self.next_feedback {
                    self.next_feedback = p.t + self.params.feedback_period;
                    if let Some(feedback) = self.feedback(now, &r, p) {
                        out.push(ActionReply::Feedback {
                            goal_id: r.info.goal_id,
                            feedback,
                        });
                    }
                }
                Cycle {
                    replies: out,
                    effect: Effect::None,
                    ended: None,
                }
            }
        }
    }

    fn check_executing(&self, r: &Running, p: &Progress) -> Option<(Ending, u16, String, Effect)> {
        let elapsed = p.t - r.accepted_t;
        if let Some(pose) = p.pose {
            let d = (pose.position() - r.goal).norm();
            if d <= self.params.xy_goal_tolerance {
                let why = format!("goal reached: the chair's centre {d:.3} m from it");
                return Some((
                    Ending::Succeeded,
                    NavigateToPoseResult::NONE,
                    why,
                    Effect::None,
                ));
            }
        }
        if elapsed > self.params.navigation_timeout {
            let why = format!(
                "timeout: not at the goal after {:.1} s (navigation_timeout)",
                self.params.navigation_timeout
            );
            return Some((
                Ending::Aborted,
                NavigateToPoseResult::TIMEOUT,
                why,
                Effect::Hold,
            ));
        }
        if !p.planned && elapsed > self.params.no_path_timeout {
            let why = format!(
                "no path to the goal within {:.1} s (no_path_timeout): {}",
                self.params.no_path_timeout,
                p.no_plan_reason.unwrap_or("no plan made")
            );
            return Some((
                Ending::Aborted,
                NavigateToPoseResult::UNKNOWN,
                why,
                Effect::Hold,
            ));
        }
        None
    }

    fn feedback(&self, now: Time, r: &Running, p: &Progress) -> Option<NavigateToPoseFeedback> {
        let pose = p.pose?;
        let frame = "map";
        let remaining_t = p.plan.last().map_or(0.0, |(_, t)| (t - p.t).max(0.0));
        Some(NavigateToPoseFeedback {
            current_pose: pose_stamped(now, frame, &pose),
            navigation_time: duration(p.t - r.accepted_t),
            estimated_time_remaining: duration(remaining_t),
            number_of_recoveries: i16::try_from(p.replans - r.replans_at_start).unwrap_or(i16::MAX),
            distance_remaining: distance_remaining(pose.position(), p.plan, r.goal) as f32,
        })
    }

    fn end(&mut self, how: Ending, code: u16, why: String, out: &mut Vec<ActionReply>) {
        let Some(r) = self.running.take() else {
            return;
        };
        let code = if how == Ending::Succeeded || how == Ending::Canceled {
            NavigateToPoseResult::NONE
        } else {
            code
        };
        let msg = if how == Ending::Succeeded {
            String::new()
        } else {
            why
        };
        let ended = Ended {
            info: r.info,
            status: how.status(),
            result: NavigateToPoseResult::new(code, msg),
        };
        let (now_answered, still): (Vec<_>, Vec<_>) = self
            .waiting
            .drain(..)
            .partition(|(_, id)| *id == r.info.goal_id);
        self.waiting = still;
        for (call_id, _) in now_answered {
            out.push(ActionReply::Result {
                call_id,
                response: NavigateToPoseGetResultResponse {
                    status: ended.status,
                    result: ended.result.clone(),
                },
            });
        }
        self.ended.push_back(ended);
        while self.ended.len() > KEPT_RESULTS {
            self.ended.pop_front();
        }
        out.push(self.status());
    }

    /// The status array: the running goal, then the ended ones, newest first.
    pub fn status(&self) -> ActionReply {
        let mut list = Vec::new();
        if let Some(r) = &self.running {
            let status = match r.phase {
                Phase::Executing => GoalStatus::STATUS_EXECUTING,
                Phase::Canceling(_) => GoalStatus::STATUS_CANCELING,
            };
            list.push(GoalStatus {
                goal_info: r.info,
                status,
            });
        }
        list.extend(self.ended.iter().rev().map(|e| GoalStatus {
            goal_info: e.info,
            status: e.status,
        }));
        ActionReply::Status(GoalStatusArray { status_list: list })
    }
}

/// What a cycle gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Cycle {
    pub replies: Vec<ActionReply>,
    pub effect: Effect,
    /// How and why the running goal ended, when it did.
    pub ended: Option<(Ending, String)>,
}

impl Default for Cycle {
    fn default() -> Self {
        Self {
            replies: Vec::new(),
            effect: Effect::None,
            ended: None,
        }
    }
}

/// Distance from `c` along the plan to its end: to the nearest plan point, then along the
/// plan; straight to `goal` without a plan, m.
pub fn distance_remaining(c: Vec2, plan: &[(Vec2, f64)], goal: Vec2) -> f64 {
    let Some(k) = (0..plan.len()).min_by(|&a, &b| {
        let (da, db) = ((plan[a].0 - c).norm(), (plan[b].0 - c).norm());
        da.total_cmp(&db)
    }) else {
        return (goal - c).norm();
    };
    let along: f64 = plan[k..].windows(2).map(|w| (w[1].0 - w[0].0).norm()).sum();
    (plan[k].0 - c).norm() + along
}

fn duration(s: f64) -> Duration {
    let s = s.max(0.0);
    let sec = s.floor().min(i32::MAX as f64);
    Duration {
        sec: sec as i32,
        nanosec: (((s - sec) * 1e9) as u32).min(999_999_999),
    }
}

fn pose_stamped(now: Time, frame: &str, pose: &Pose2) -> PoseStamped {
    use folla_msgs::geometry_msgs::{Point, Pose};
    use folla_msgs::std_msgs::Header;
    PoseStamped {
        header: Header::new(now, frame),
        pose: Pose {
            position: Point::new(pose.x, pose.y, 0.0),
            orientation: folla_msgs::quaternion::from_yaw(pose.yaw),
        },
    }
}
