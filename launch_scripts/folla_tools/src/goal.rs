//! The command line of `folla_goal X Y [YAW] [--frame FRAME] [--action]`, the goal it publishes
//! and, with `--action`, its progress line and exit codes.

use clap::Parser;
use folla_msgs::action_msgs::GoalStatus;
use folla_msgs::geometry_msgs::{Point, Pose, PoseStamped};
use folla_msgs::nav2_msgs::NavigateToPoseFeedback;
use folla_msgs::std_msgs::Header;
use folla_msgs::{quaternion, Time};

/// Publishes one goal (geometry_msgs/PoseStamped) on /goal_pose, then exits; or, with
/// --action, sends it to the navigate_to_pose action and waits for the result.
///
/// Without --action: waits until a subscriber is matched (at most 5 s; then it publishes
/// anyway and warns), publishes once (reliable, volatile, keep last 1), lingers 1 s for
/// reliable delivery and exits 0. The stamp is the node clock's now (`/clock` time with
/// `use_sim_time:=true`). Prints one line `GOAL {json}` on stdout.
///
/// With --action: waits for the /navigate_to_pose server (at most 10 s), sends the goal
/// (nav2_msgs/action/NavigateToPose), prints a progress line per feedback (at most every
/// 0.5 s) and a closing `RESULT {json}` line; Ctrl-C cancels the goal and waits for its end.
/// Exit codes: 0 succeeded, 3 aborted, 4 canceled, 5 rejected, 1 no server or DDS failure,
/// 2 bad command line.
#[derive(Debug, Clone, PartialEq, Parser)]
#[command(version, allow_negative_numbers = true)]
pub struct GoalArgs {
    /// Goal position x, m, in FRAME.
    #[arg(value_parser = finite)]
    pub x: f64,
    /// Goal position y, m, in FRAME.
    #[arg(value_parser = finite)]
    pub y: f64,
    /// Goal heading, rad, counter-clockwise from x.
    #[arg(value_parser = finite, default_value_t = 0.0)]
    pub yaw: f64,
    /// Frame of the goal.
    #[arg(long, default_value = "map", value_parser = frame_name)]
    pub frame: String,
    /// Send the goal to the navigate_to_pose action instead of /goal_pose, print its
    /// progress and exit with its result.
    #[arg(long)]
    pub action: bool,
}

/// Exit code of a goal that succeeded.
pub const EXIT_SUCCEEDED: u8 = 0;
/// Exit code when the server is missing or DDS fails.
pub const EXIT_FAILURE: u8 = 1;
/// Exit code of an aborted goal.
pub const EXIT_ABORTED: u8 = 3;
/// Exit code of a canceled goal.
pub const EXIT_CANCELED: u8 = 4;
/// Exit code of a goal the server rejected.
pub const EXIT_REJECTED: u8 = 5;

/// The exit code for a goal's final `action_msgs/GoalStatus` status.
pub fn exit_code(status: i8) -> u8 {
    match status {
        GoalStatus::STATUS_SUCCEEDED => EXIT_SUCCEEDED,
        GoalStatus::STATUS_ABORTED => EXIT_ABORTED,
        GoalStatus::STATUS_CANCELED => EXIT_CANCELED,
        _ => EXIT_FAILURE,
    }
}

/// The name of a goal status.
pub fn status_name(status: i8) -> &'static str {
    match status {
        GoalStatus::STATUS_ACCEPTED => "accepted",
        GoalStatus::STATUS_EXECUTING => "executing",
        GoalStatus::STATUS_CANCELING => "canceling",
        GoalStatus::STATUS_SUCCEEDED => "succeeded",
        GoalStatus::STATUS_CANCELED => "canceled",
        GoalStatus::STATUS_ABORTED => "aborted",
        _ => "unknown",
    }
}

/// One progress line from the action's feedback.
pub fn progress_line(f: &NavigateToPoseFeedback) -> String {
    let s = |d: &folla_msgs::Duration| d.sec as f64 + d.nanosec as f64 * 1e-9;
    let p = &f.current_pose.pose.position;
    format!(
        "at ({:.2}, {:.2}): {:.2} m remaining, ETA {:.1} s, {:.1} s elapsed, {} recoveries",
        p.x,
        p.y,
        f.distance_remaining,
        s(&f.estimated_time_remaining),
        s(&f.navigation_time),
        f.number_of_recoveries
    )
}

fn finite(s: &str) -> Result<f64, String> {
    s.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("`{s}` is not a finite number"))
}

fn frame_name(s: &str) -> Result<String, String> {
    if s.is_empty() {
        return Err("a frame name is not empty".into());
    }
    Ok(s.to_string())
}

/// A negative number in a form clap takes for a number: clap reads `-` followed by digits,
/// one `.` after them and an unsigned exponent as a negative number, anything else as an
/// option, but this command line has always taken every `-` followed by a digit or `.` as a
/// number (`-.5`, `-3e-1`). Such an argument is rewritten as Rust prints its value (plain
/// decimal, the same `f64` when read back); every other argument is returned as it is.
pub fn plain_negative_number(arg: String) -> String {
    let looks_numeric = arg
        .strip_prefix('-')
        .is_some_and(|rest| rest.starts_with(|c: char| c.is_ascii_digit() || c == '.'));
    match arg.parse::<f64>() {
        Ok(v) if looks_numeric && v.is_finite() => format!("{v}"),
        _ => arg,
    }
}

impl GoalArgs {
    /// The goal message, stamped `stamp`.
    pub fn pose_stamped(&self, stamp: Time) -> PoseStamped {
        PoseStamped {
            header: Header::new(stamp, self.frame.clone()),
            pose: Pose {
                position: Point {
                    x: self.x,
                    y: self.y,
                    z: 0.0,
                },
                orientation: quaternion::from_yaw(self.yaw),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::error::ErrorKind;

    fn parse(a: &[&str]) -> Result<GoalArgs, clap::Error> {
        let argv = std::iter::once("folla_goal".to_string())
            .chain(a.iter().map(|s| plain_negative_number(s.to_string())));
        GoalArgs::try_parse_from(argv)
    }

    #[test]
    fn numbers_frame_and_negative_values() {
        let g = parse(&["7", "-2.5", "--frame", "odom", "1.25"]).unwrap();
        assert_eq!((g.x, g.y, g.yaw), (7.0, -2.5, 1.25));
        assert_eq!(g.frame, "odom");
        let g = parse(&["--frame=base_link", ".5", "-.5"]).unwrap();
        assert_eq!(
            (g.x, g.y, g.yaw, g.frame.as_str()),
            (0.5, -0.5, 0.0, "base_link")
        );
        let g = parse(&["-1", "-2", "-3e-1"]).unwrap();
        assert_eq!((g.x, g.y, g.yaw), (-1.0, -2.0, -0.3));
        let msg = parse(&["1", "2", "3.0"])
            .unwrap()
            .pose_stamped(Time::new(4, 5));
        assert_eq!(msg.header.frame_id, "map");
        assert_eq!(msg.header.stamp, Time::new(4, 5));
        assert_eq!((msg.pose.position.x, msg.pose.position.y), (1.0, 2.0));
        let q = msg.pose.orientation;
        assert!((q.z - 1.5f64.sin()).abs() < 1e-12 && (q.w - 1.5f64.cos()).abs() < 1e-12);
    }

    #[test]
    fn action_flag_exit_codes_and_progress_line() {
        assert!(parse(&["1", "2", "--action"]).unwrap().action);
        assert!(!parse(&["1", "2"]).unwrap().action);
        let codes: Vec<u8> = [4, 6, 5, 0, 2].into_iter().map(exit_code).collect();
        assert_eq!(codes, vec![0, 3, 4, 1, 1]);
        assert_eq!(status_name(5), "canceled");
        let mut f = NavigateToPoseFeedback {
            distance_remaining: 3.25,
            number_of_recoveries: 2,
            ..Default::default()
        };
        f.current_pose.pose.position.x = 1.5;
        f.estimated_time_remaining = folla_msgs::Duration {
            sec: 6,
            nanosec: 500_000_000,
        };
        f.navigation_time.sec = 4;
        assert_eq!(
            progress_line(&f),
            "at (1.50, 0.00): 3.25 m remaining, ETA 6.5 s, 4.0 s elapsed, 2 recoveries"
        );
    }

    #[test]
    fn only_negative_numbers_are_rewritten() {
        assert_eq!(plain_negative_number("-.25".into()), "-0.25");
        assert_eq!(plain_negative_number("-3e-1".into()), "-0.3");
        assert_eq!(plain_negative_number("-1E2".into()), "-100");
        for same in [
            "-.", "-.5x", "-0.5", "-2", ".5", "3e-1", "-inf", "-nan", "--frame", "-p", "a:=-.5",
        ] {
            assert_eq!(plain_negative_number(same.into()), same);
        }
    }

    #[test]
    fn bad_command_lines() {
        let bad = |a: &[&str]| parse(a).unwrap_err();
        assert_eq!(bad(&["1"]).kind(), ErrorKind::MissingRequiredArgument);
        assert_eq!(bad(&[]).kind(), ErrorKind::MissingRequiredArgument);
        assert_eq!(
            bad(&["1", "2", "3", "4"]).kind(),
            ErrorKind::UnknownArgument
        );
        let e = bad(&["1", "abc"]);
        assert_eq!(e.kind(), ErrorKind::ValueValidation);
        assert!(
            e.to_string().contains("`abc` is not a finite number"),
            "{e}"
        );
        assert!(e.to_string().contains("<Y>"), "{e}");
        for a in [
            &["nan", "1"][..],
            &["1", "2", "inf"],
            &["1", "2", "--frame="],
        ] {
            assert_eq!(bad(a).kind(), ErrorKind::ValueValidation, "{a:?}");
        }
        assert_eq!(bad(&["1", "2", "--frame"]).kind(), ErrorKind::InvalidValue);
        assert_eq!(
            bad(&["--speed", "1", "2"]).kind(),
            ErrorKind::UnknownArgument
        );
        assert_eq!(bad(&["-h"]).kind(), ErrorKind::DisplayHelp);
        for e in [bad(&["1"]), bad(&["1", "x"]), bad(&["--speed", "1", "2"])] {
            assert_eq!(e.exit_code(), 2);
        }
    }
}
