//! The command line of `folla_goal X Y [YAW] [--frame FRAME]` and the goal it publishes.

use folla_msgs::geometry_msgs::{Point, Pose, PoseStamped};
use folla_msgs::std_msgs::Header;
use folla_msgs::{quaternion, Time};
use thiserror::Error;

/// Usage text of `folla_goal`.
pub const USAGE: &str = "usage: folla_goal X Y [YAW] [--frame FRAME] [--ros-args ...]
  X, Y   goal position, m, in FRAME
  YAW    goal heading, rad, counter-clockwise from x (default 0)
  FRAME  frame of the goal (default map)
Publishes one geometry_msgs/PoseStamped on /goal_pose (reliable, volatile, keep last 1).";

/// A bad `folla_goal` command line (the binary exits with code 2).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GoalArgsError {
    /// `-h` / `--help`.
    #[error("{USAGE}")]
    Help,
    /// A coordinate is not a finite number.
    #[error("{name} = `{value}` is not a finite number\n{USAGE}")]
    BadNumber {
        /// X, Y or YAW.
        name: &'static str,
        /// As typed.
        value: String,
    },
    /// Fewer than two or more than three numbers.
    #[error("expected X Y [YAW], got {0} number(s)\n{USAGE}")]
    Count(usize),
    /// An option this tool does not know, or `--frame` without a value.
    #[error("{0}\n{USAGE}")]
    Option(String),
}

/// What `folla_goal` was asked to publish.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalArgs {
    /// Position x, m.
    pub x: f64,
    /// Position y, m.
    pub y: f64,
    /// Heading, rad.
    pub yaw: f64,
    /// Frame id of the goal.
    pub frame: String,
}

fn looks_numeric(s: &str) -> bool {
    let rest = s.strip_prefix('-').unwrap_or(s);
    rest.starts_with(|c: char| c.is_ascii_digit() || c == '.')
}

impl GoalArgs {
    /// Parses the tool's own arguments (those outside `--ros-args`). Numbers may be negative
    /// (`-1.5` is a number, not an option).
    pub fn parse<S: AsRef<str>>(args: &[S]) -> Result<Self, GoalArgsError> {
        let mut numbers: Vec<&str> = Vec::new();
        let mut frame = String::from("map");
        let mut it = args.iter().map(AsRef::as_ref);
        while let Some(a) = it.next() {
            match a {
                "-h" | "--help" => return Err(GoalArgsError::Help),
                "--frame" => match it.next() {
                    Some(f) if !f.is_empty() => frame = f.to_string(),
                    _ => return Err(GoalArgsError::Option("--frame needs a frame name".into())),
                },
                s if s.starts_with("--frame=") => {
                    frame = s["--frame=".len()..].to_string();
                    if frame.is_empty() {
                        return Err(GoalArgsError::Option("--frame needs a frame name".into()));
                    }
                }
                s if s.starts_with('-') && !looks_numeric(s) => {
                    return Err(GoalArgsError::Option(format!("unknown option `{s}`")))
                }
                s => numbers.push(s),
            }
        }
        if !(2..=3).contains(&numbers.len()) {
            return Err(GoalArgsError::Count(numbers.len()));
        }
        let names = ["X", "Y", "YAW"];
        let mut values = [0.0; 3];
        for (i, s) in numbers.iter().enumerate() {
            values[i] = s
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| GoalArgsError::BadNumber {
                    name: names[i],
                    value: (*s).to_string(),
                })?;
        }
        Ok(Self {
            x: values[0],
            y: values[1],
            yaw: values[2],
            frame,
        })
    }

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

    #[test]
    fn numbers_frame_and_negative_values() {
        let g = GoalArgs::parse(&["7", "-2.5", "--frame", "odom", "1.25"]).unwrap();
        assert_eq!((g.x, g.y, g.yaw), (7.0, -2.5, 1.25));
        assert_eq!(g.frame, "odom");
        let g = GoalArgs::parse(&["--frame=base_link", ".5", "-.5"]).unwrap();
        assert_eq!(
            (g.x, g.y, g.yaw, g.frame.as_str()),
            (0.5, -0.5, 0.0, "base_link")
        );
        let msg = GoalArgs::parse(&["1", "2", "3.0"])
            .unwrap()
            .pose_stamped(Time::new(4, 5));
        assert_eq!(msg.header.frame_id, "map");
        assert_eq!(msg.header.stamp, Time::new(4, 5));
        assert_eq!((msg.pose.position.x, msg.pose.position.y), (1.0, 2.0));
        let q = msg.pose.orientation;
        assert!((q.z - 1.5f64.sin()).abs() < 1e-12 && (q.w - 1.5f64.cos()).abs() < 1e-12);
    }

    #[test]
    fn bad_command_lines() {
        let bad = |a: &[&str]| GoalArgs::parse(a).unwrap_err();
        assert!(matches!(bad(&["1"]), GoalArgsError::Count(1)));
        assert!(matches!(
            bad(&["1", "2", "3", "4"]),
            GoalArgsError::Count(4)
        ));
        assert!(matches!(bad(&[]), GoalArgsError::Count(0)));
        assert_eq!(
            bad(&["1", "abc"]),
            GoalArgsError::BadNumber {
                name: "Y",
                value: "abc".into()
            }
        );
        assert!(matches!(
            bad(&["nan", "1"]),
            GoalArgsError::BadNumber { name: "X", .. }
        ));
        assert!(matches!(
            bad(&["1", "2", "inf"]),
            GoalArgsError::BadNumber { name: "YAW", .. }
        ));
        assert!(matches!(
            bad(&["1", "2", "--frame"]),
            GoalArgsError::Option(_)
        ));
        assert!(matches!(
            bad(&["1", "2", "--frame="]),
            GoalArgsError::Option(_)
        ));
        assert!(matches!(
            bad(&["--speed", "1", "2"]),
            GoalArgsError::Option(_)
        ));
        assert!(matches!(bad(&["-h"]), GoalArgsError::Help));
        assert!(bad(&["1", "x"]).to_string().contains("usage: folla_goal"));
    }
}
