//! `folla_msgs/ObstacleArray` ⇄ [`Obstacle`]s: perception's tracks (and the simulator's ground
//! truth on `/sim/pedestrians`) out, the planner's and the controller's pedestrians in.
//!
//! One rule for what a reader skips: the whole message is refused when its frame is not the
//! reader's; otherwise an entry with a non-finite field or a negative radius, or repeating an
//! earlier entry's track id, is skipped (with the reason) and the others are used.

use super::{check_frame, ConvertError};
use folla_msgs::folla_msgs::{Obstacle as ObstacleMsg, ObstacleArray};
use folla_msgs::geometry_msgs::{Point, Vector3};
use folla_msgs::std_msgs::Header;
use folla_msgs::Time;
use folla_types::{Obstacle, Vec2};

/// The obstacles as an `ObstacleArray` in `frame`.
pub fn obstacle_array(stamp: Time, frame: &str, obstacles: &[Obstacle]) -> ObstacleArray {
    ObstacleArray {
        header: Header::new(stamp, frame),
        obstacles: obstacles.iter().map(obstacle_msg).collect(),
    }
}

fn obstacle_msg(o: &Obstacle) -> ObstacleMsg {
    ObstacleMsg {
        id: o.id,
        position: Point::new(o.position.x, o.position.y, 0.0),
        velocity: Vector3::new(o.velocity.x, o.velocity.y, 0.0),
        radius: o.radius,
    }
}

/// A decoded `ObstacleArray`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Decoded {
    /// The usable obstacles, in message order.
    pub obstacles: Vec<Obstacle>,
    /// Why each skipped entry was skipped.
    pub skipped: Vec<String>,
    /// The message's stamp, s.
    pub stamp: f64,
}

/// An `ObstacleArray` read in `frame` (see the module doc for what is skipped).
pub fn obstacles(msg: &ObstacleArray, frame: &str) -> Result<Decoded, ConvertError> {
    check_frame(&msg.header.frame_id, frame)?;
    let mut out = Decoded {
        obstacles: Vec::with_capacity(msg.obstacles.len()),
        skipped: Vec::new(),
        stamp: msg.header.stamp.as_seconds(),
    };
    for m in &msg.obstacles {
        let o = Obstacle::new(
            m.id,
            Vec2::new(m.position.x, m.position.y),
            Vec2::new(m.velocity.x, m.velocity.y),
            m.radius,
        );
        if let Err(e) = o.validate() {
            out.skipped.push(e.to_string());
        } else if out.obstacles.iter().any(|k| k.id == o.id) {
            out.skipped
                .push(format!("obstacle {}: track id repeated", o.id));
        } else {
            out.obstacles.push(o);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn ob(id: u32, x: f64, r: f64) -> Obstacle {
        Obstacle::new(id, Vec2::new(x, 1.0), Vec2::new(0.1, -0.2), r)
    }

    #[test]
    fn bad_entries_are_skipped_with_their_reason_and_a_wrong_frame_refuses_all() {
        let mut msg = obstacle_array(
            Time::from_seconds(2.5),
            "map",
            &[
                ob(1, 1.0, 0.3),
                ob(2, 2.0, -0.1),
                ob(1, 3.0, 0.3),
                ob(3, 4.0, 0.3),
            ],
        );
        msg.obstacles[3].velocity.x = f64::NAN;
        let d = obstacles(&msg, "map").unwrap();
        assert_eq!(d.obstacles, vec![ob(1, 1.0, 0.3)]);
        assert_eq!(d.skipped.len(), 3);
        assert!(d.skipped[0].contains("negative"), "{:?}", d.skipped);
        assert!(d.skipped[1].contains("repeated"), "{:?}", d.skipped);
        assert!(d.skipped[2].contains("non-finite"), "{:?}", d.skipped);
        assert_eq!(d.stamp, 2.5);
        assert!(obstacles(&msg, "odom").is_err());
    }

    proptest! {
        #[test]
        fn round_trip(list in prop::collection::vec((0u32..50, -20.0f64..20.0, -20.0f64..20.0,
                                                     -2.0f64..2.0, -2.0f64..2.0, 0.0f64..2.0), 0..30)) {
            let mut seen = std::collections::BTreeSet::new();
            let obs: Vec<Obstacle> = list.into_iter()
                .filter(|(id, ..)| seen.insert(*id))
                .map(|(id, x, y, vx, vy, r)| Obstacle::new(id, Vec2::new(x, y), Vec2::new(vx, vy), r))
                .collect();
            let msg = obstacle_array(Time::from_seconds(1.0), "map", &obs);
            let d = obstacles(&msg, "map").unwrap();
            prop_assert_eq!(&d.obstacles, &obs);
            prop_assert!(d.skipped.is_empty());
            prop_assert_eq!(obstacle_array(Time::from_seconds(1.0), "map", &d.obstacles), msg);
        }
    }
}
