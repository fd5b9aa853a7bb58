//! The command line of `folla_goal X Y [YAW] [--frame FRAME]` and the goal it publishes.

use clap::Parser;
use folla_msgs::geometry_msgs::{Point, Pose, PoseStamped};
use folla_msgs::std_msgs::Header;
use folla_msgs::{quaternion, Time};

/// Publishes one goal (geometry_msgs/PoseStamped) on /goal_pose, then exits.
///
/// Waits until a subscriber is matched (at most 5 s; then it publishes anyway and warns),
/// publishes once (reliable, volatile, keep last 1), lingers 1 s for reliable delivery and
/// exits 0. The stamp is the node clock's now (`/clock` time with `use_sim_time:=true`).
/// Prints one line `GOAL {json}` on stdout.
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
