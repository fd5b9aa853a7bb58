//! The QoS presets of docs/interfaces.md ("Topics"), one function per use.
//!
//! The rule: publishers are reliable (a reliable writer matches reliable *and*
//! best-effort readers, so RViz and rclpy tools see everything); subscribers to sensor data
//! and `/goal_pose` are best effort so they match any publisher. Latched topics (`/tf_static`,
//! `/map`, `/plan`) are transient local on both sides: a late reader only gets the last
//! sample if it asks for transient local too.

use ros2_client::qos::{Durability, History, QosProfile, Reliability, WhenFull};

const fn keep_last(depth: usize) -> History {
    History::KeepLast { depth }
}

const RELIABLE: Reliability = Reliability::Reliable {
    when_full: WhenFull::DEFAULT,
};

/// `/scan_front`, `/scan_rear`, `/cloud` publisher: reliable, volatile, keep last 5 (a scan
/// is only useful while fresh; 5 bridges a short reader stall at 15 Hz).
pub const fn sensor_publisher() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(RELIABLE)
        .durability(Durability::Volatile)
        .history(keep_last(5))
}

/// Sensor subscriber (`/scan_*`, `/cloud`): best effort so it matches any publisher
/// (sick_scan_xd publishes best effort), keep last 5.
pub const fn sensor_subscriber() -> QosProfile {
    QosProfile::subscription_default()
        .reliability(Reliability::BestEffort)
        .durability(Durability::Volatile)
        .history(keep_last(5))
}

/// `/odom` (both sides): reliable, keep last 10 (odometry at 50 Hz; the controller needs
/// every update but only the newest matters).
pub const fn odom() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(RELIABLE)
        .durability(Durability::Volatile)
        .history(keep_last(10))
}

/// `/tf` (both sides): reliable, keep last 100 (tf2_ros's own depth: bursts of transforms
/// must not be dropped before the buffer has them).
pub const fn tf() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(RELIABLE)
        .durability(Durability::Volatile)
        .history(keep_last(100))
}

/// `/tf_static` (both sides): reliable, transient local, keep last 1 — all static transforms
/// go in one message, and late joiners get it.
pub const fn tf_static() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(RELIABLE)
        .durability(Durability::TransientLocal)
        .history(keep_last(1))
}

/// `/clock` (both sides): best effort, keep last 1 — a lost tick is superseded by the next.
pub const fn clock() -> QosProfile {
    QosProfile::subscription_default()
        .reliability(Reliability::BestEffort)
        .durability(Durability::Volatile)
        .history(keep_last(1))
}

/// `/map`, `/plan` (both sides): reliable, transient local, keep last 1 — the latest map or
/// plan is state, so a node that starts later still receives it.
pub const fn latched() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(RELIABLE)
        .durability(Durability::TransientLocal)
        .history(keep_last(1))
}

/// Commands and state messages where only the newest counts (`/cmd_vel`, `/obstacles`,
/// `/sim/pedestrians`, `~/markers`, `/goal_pose` publisher): reliable, volatile, keep last 1.
pub const fn command() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(RELIABLE)
        .durability(Durability::Volatile)
        .history(keep_last(1))
}

/// Subscriber to `/cmd_vel`, `/obstacles`, `/sim/pedestrians`: reliable, keep last 1 (same
/// as the publisher; all our publishers are reliable).
pub const fn command_subscriber() -> QosProfile {
    command()
}

/// `/goal_pose` subscriber: best effort, keep last 1, so it matches RViz, `ros2 topic pub`
/// and any other publisher whatever its reliability.
pub const fn goal_subscriber() -> QosProfile {
    QosProfile::subscription_default()
        .reliability(Reliability::BestEffort)
        .durability(Durability::Volatile)
        .history(keep_last(1))
}

/// Services (`/replan`), request and reply: ROS 2's service default, reliable, volatile,
/// keep last 10.
pub const fn service() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(RELIABLE)
        .durability(Durability::Volatile)
        .history(keep_last(10))
}

/// An action's feedback topic (`…/_action/feedback`): reliable, volatile, keep last 10
/// (rclcpp's and rclpy's action default).
pub const fn action_feedback() -> QosProfile {
    service()
}

/// An action's status topic (`…/_action/status`): reliable, transient local, keep last 1
/// (rcl_action's status default: a client joining late gets the goals' states).
pub const fn action_status() -> QosProfile {
    latched()
}

/// `/global_planner/diagnostics` publisher: reliable, volatile, keep last 10, so a burst of
/// plan records is queued, not collapsed (the runner must not miss one).
pub const fn diagnostics_queue() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(RELIABLE)
        .durability(Durability::Volatile)
        .history(keep_last(10))
}

/// A reader of every `~/diagnostics` status (the runner's): reliable, volatile, keep last
/// 100, deep enough for a step at 10 Hz with room for a stall.
pub const fn diagnostics_reader() -> QosProfile {
    QosProfile::subscription_default()
        .reliability(RELIABLE)
        .durability(Durability::Volatile)
        .history(keep_last(100))
}

/// `~/inputs` (a node's input records, for replay): reliable, transient local, keep last
/// 1000, so a recorder that joins a moment late still gets the first records (the parameters),
/// and a burst of scans waits in the history instead of being dropped.
pub const fn input_log() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(RELIABLE)
        .durability(Durability::TransientLocal)
        .history(keep_last(1000))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn depth(q: &QosProfile) -> usize {
        match q.history {
            History::KeepLast { depth } => depth,
            History::KeepAll => usize::MAX,
        }
    }

    #[test]
    fn presets_follow_the_contract_table() {
        let reliable = |q: &QosProfile| matches!(q.reliability, Reliability::Reliable { .. });
        let transient = |q: &QosProfile| q.durability == Durability::TransientLocal;
        // (preset, reliable, transient local, depth)
        let table = [
            (sensor_publisher(), true, false, 5),
            (sensor_subscriber(), false, false, 5),
            (odom(), true, false, 10),
            (tf(), true, false, 100),
            (tf_static(), true, true, 1),
            (clock(), false, false, 1),
            (latched(), true, true, 1),
            (command(), true, false, 1),
            (command_subscriber(), true, false, 1),
            (goal_subscriber(), false, false, 1),
            (service(), true, false, 10),
            (action_feedback(), true, false, 10),
            (action_status(), true, true, 1),
        ];
        for (i, (q, rel, tl, d)) in table.iter().enumerate() {
            assert_eq!(reliable(q), *rel, "row {i}");
            assert_eq!(transient(q), *tl, "row {i}");
            assert_eq!(depth(q), *d, "row {i}");
        }
    }

    #[test]
    fn every_publisher_is_reliable_so_best_effort_readers_match() {
        for q in [
            sensor_publisher(),
            odom(),
            tf(),
            tf_static(),
            latched(),
            command(),
        ] {
            assert!(matches!(q.reliability, Reliability::Reliable { .. }));
        }
    }
}
