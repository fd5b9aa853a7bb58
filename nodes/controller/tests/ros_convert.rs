//! The controller's messages: `/plan` → trajectory (bad stamps and wrong frames refused),
//! `/odom`, `/obstacles` (bad entries skipped and counted), the command never non-finite,
//! diagnostics and markers.

use folla_controller::ros_convert::{self, NodeFigures};
use folla_controller::{Controller, ControllerParams};
use folla_msgs::folla_msgs::{Obstacle as ObstacleMsg, ObstacleArray};
use folla_msgs::geometry_msgs::{Point, Pose, PoseStamped, Vector3};
use folla_msgs::nav_msgs::{Odometry, Path};
use folla_msgs::std_msgs::Header;
use folla_msgs::visualization_msgs::Marker;
use folla_msgs::Time;
use folla_ros::convert::{self, ConvertError};
use folla_types::{Pose2, Twist2, Vec2};

/// A straight line along x at `speed` m/s, one pose every `dt` s from `t0`.
fn line_path(frame: &str, t0: f64, dt: f64, n: usize, speed: f64) -> Path {
    Path {
        header: Header::new(Time::from_seconds(t0), frame),
        poses: (0..n)
            .map(|k| {
                let t = t0 + k as f64 * dt;
                PoseStamped {
                    header: Header::new(Time::from_seconds(t), frame),
                    pose: Pose::from_xy_yaw(0.25 + speed * (t - t0), 1.0, 0.0),
                }
            })
            .collect(),
    }
}

#[test]
fn path_becomes_a_trajectory_with_rebuilt_velocities() {
    let path = line_path("map", 10.0, 0.2, 11, 0.4);
    let traj = convert::path::trajectory(&path, "map").unwrap();
    assert_eq!(traj.points().len(), 11);
    assert!((traj.start_time() - 10.0).abs() < 1e-9);
    assert!((traj.end_time() - 12.0).abs() < 1e-9);
    // Interior velocities: central differences of a uniform motion = 0.4 m/s along x.
    for p in &traj.points()[..10] {
        assert!((p.velocity.x - 0.4).abs() < 1e-6, "{:?}", p.velocity);
        assert!(p.velocity.y.abs() < 1e-9);
    }
    // The last point is at rest (the goal).
    assert_eq!(traj.last().velocity, Vec2::zeros());
    let mid = traj.sample(11.0);
    assert!((mid.position.x - (0.25 + 0.4)).abs() < 1e-6);
    assert!((mid.position.y - 1.0).abs() < 1e-9);
}

#[test]
fn path_with_non_increasing_stamps_is_refused_and_the_old_trajectory_kept() {
    let good = line_path("map", 0.0, 0.2, 5, 0.3);
    let mut bad = line_path("map", 0.0, 0.2, 5, 0.3);
    bad.poses[3].header.stamp = bad.poses[2].header.stamp; // repeated stamp
    let err = convert::path::trajectory(&bad, "map").unwrap_err();
    assert!(matches!(err, ConvertError::Invalid(_)), "{err:?}");
    let mut backwards = line_path("map", 0.0, 0.2, 5, 0.3);
    backwards.poses[4].header.stamp = Time::from_seconds(0.1);
    assert!(convert::path::trajectory(&backwards, "map").is_err());

    // As the node does: only a converted plan reaches the controller.
    let mut c = Controller::new(ControllerParams::default()).unwrap();
    c.set_trajectory(convert::path::trajectory(&good, "map").unwrap());
    if let Ok(t) = convert::path::trajectory(&bad, "map") {
        c.set_trajectory(t);
    }
    assert_eq!(c.trajectory().unwrap().points().len(), 5);
    assert!((c.trajectory().unwrap().end_time() - 0.8).abs() < 1e-9);
}

#[test]
fn path_in_a_wrong_frame_is_refused() {
    let path = line_path("odom", 0.0, 0.2, 5, 0.3);
    let err = convert::path::trajectory(&path, "map").unwrap_err();
    assert_eq!(
        err,
        ConvertError::WrongFrame {
            got: "odom".into(),
            expected: "map".into()
        }
    );
    // A pose with its own wrong frame inside a `map` path, too.
    let mut mixed = line_path("map", 0.0, 0.2, 5, 0.3);
    mixed.poses[2].header.frame_id = "base_link".into();
    assert!(matches!(
        convert::path::trajectory(&mixed, "map"),
        Err(ConvertError::WrongFrame { .. })
    ));
    // A leading slash is the same frame.
    assert!(convert::path::trajectory(&line_path("/map", 0.0, 0.2, 5, 0.3), "map").is_ok());
}

#[test]
fn path_with_nan_or_no_poses_is_refused() {
    let mut nan = line_path("map", 0.0, 0.2, 5, 0.3);
    nan.poses[1].pose.position.y = f64::NAN;
    assert_eq!(
        convert::path::trajectory(&nan, "map"),
        Err(ConvertError::NonFinite("path position"))
    );
    let empty = Path {
        header: Header::new(Time::from_seconds(0.0), "map"),
        poses: vec![],
    };
    assert!(convert::path::trajectory(&empty, "map").is_err());
}

#[test]
fn odometry_gives_twist_and_stamp_and_refuses_nan() {
    let mut o = Odometry {
        header: Header::new(Time::from_seconds(3.5), "odom"),
        child_frame_id: "base_link".into(),
        ..Odometry::default()
    };
    o.twist.twist.linear.x = 0.4;
    o.twist.twist.angular.z = -0.2;
    let (tw, stamp) = convert::odometry::twist(&o).unwrap();
    assert_eq!((tw.v, tw.omega), (0.4, -0.2));
    assert!((stamp - 3.5).abs() < 1e-9);
    o.twist.twist.angular.z = f64::NAN;
    assert!(convert::odometry::twist(&o).is_err());
}

#[test]
fn obstacles_keep_invalid_items_for_the_library_to_skip_and_check_the_frame() {
    let msg = ObstacleArray {
        header: Header::new(Time::from_seconds(1.0), "map"),
        obstacles: vec![
            ObstacleMsg {
                id: 7,
                position: Point {
                    x: 2.0,
                    y: 1.0,
                    z: 0.0,
                },
                velocity: Vector3 {
                    x: -0.2,
                    y: 0.0,
                    z: 0.0,
                },
                radius: 0.3,
            },
            ObstacleMsg {
                id: 8,
                position: Point {
                    x: f64::NAN,
                    y: 1.0,
                    z: 0.0,
                },
                radius: 0.3,
                ..ObstacleMsg::default()
            },
            ObstacleMsg {
                id: 9,
                position: Point {
                    x: 3.0,
                    y: 1.0,
                    z: 0.0,
                },
                radius: -1.0,
                ..ObstacleMsg::default()
            },
        ],
    };
    let d = convert::obstacles::obstacles(&msg, "map").unwrap();
    assert_eq!(d.obstacles.len(), 1);
    assert_eq!(d.obstacles[0].id, 7);
    assert_eq!(d.obstacles[0].velocity, Vec2::new(-0.2, 0.0));
    assert_eq!(d.skipped.len(), 2, "{:?}", d.skipped);

    // The library is handed the good one and still gives a finite command.
    let mut c = Controller::new(ControllerParams::default()).unwrap();
    c.set_trajectory(
        convert::path::trajectory(&line_path("map", 0.0, 0.2, 41, 0.3), "map").unwrap(),
    );
    let out = c.step(
        0.0,
        Pose2::new(0.0, 1.0, 0.0),
        Twist2::new(0.0, 0.0),
        0.0,
        &d.obstacles,
    );
    assert!(out.cmd.v.is_finite() && out.cmd.omega.is_finite());

    let mut wrong = msg.clone();
    wrong.header.frame_id = "odom".into();
    assert!(matches!(
        convert::obstacles::obstacles(&wrong, "map"),
        Err(ConvertError::WrongFrame { .. })
    ));
}

#[test]
fn command_is_never_non_finite() {
    let t = convert::twist::twist(&Twist2::new(f64::NAN, 0.3));
    assert_eq!((t.linear.x, t.angular.z), (0.0, 0.0));
    let t = convert::twist::twist(&Twist2::new(0.25, -0.5));
    assert_eq!((t.linear.x, t.angular.z), (0.25, -0.5));
    let s = convert::twist::twist_stamped(Time::from_seconds(2.0), &Twist2::new(0.1, 0.0));
    assert_eq!(s.header.frame_id, "base_link");
    assert_eq!(s.twist.linear.x, 0.1);
}

#[test]
fn diagnostics_and_markers_of_a_real_step() {
    let mut c = Controller::new(ControllerParams::default()).unwrap();
    c.set_trajectory(
        convert::path::trajectory(&line_path("map", 0.0, 0.2, 41, 0.3), "map").unwrap(),
    );
    let ped = folla_types::Obstacle::new(3, Vec2::new(2.0, 1.2), Vec2::new(-0.2, 0.0), 0.3);
    let out = c.step(
        0.0,
        Pose2::new(0.0, 1.0, 0.0),
        Twist2::new(0.0, 0.0),
        0.0,
        &[ped],
    );
    let figures = NodeFigures {
        solve_time_ms: 1.5,
        replans: 2,
        replan_pending: false,
    };
    let d = ros_convert::diagnostics(Time::from_seconds(0.0), &out, &figures);
    assert_eq!(d.status.len(), 1);
    let s = &d.status[0];
    assert_eq!(s.name, "mpc");
    let get = |k: &str| {
        s.values
            .iter()
            .find(|kv| kv.key == k)
            .map(|kv| kv.value.clone())
            .unwrap_or_else(|| panic!("no key {k}"))
    };
    let te: f64 = get("tracking_error").parse().unwrap();
    assert!((te - out.diagnostics.tracking_error.unwrap()).abs() < 1e-6);
    assert_eq!(get("solve_time_ms"), "1.500");
    assert_eq!(get("replans"), "2");
    assert_eq!(
        get("solver_iterations"),
        out.diagnostics.solver_iterations.to_string()
    );
    assert_eq!(
        get("constrained_pedestrians"),
        out.diagnostics.constrained_pedestrians.len().to_string()
    );
    for k in [
        "slack_personal_space_max",
        "slack_acceleration",
        "slack_wall",
        "solver_status",
        "status",
    ] {
        get(k);
    }

    let m = ros_convert::markers(Time::from_seconds(0.0), "map", &out.diagnostics);
    assert_eq!(m.markers[0].action, Marker::DELETEALL);
    let ns: Vec<&str> = m.markers.iter().skip(1).map(|m| m.ns.as_str()).collect();
    assert!(
        ns.contains(&"reference") && ns.contains(&"predicted_p"),
        "{ns:?}"
    );
    assert_eq!(
        ns.iter().filter(|n| **n == "personal_space").count(),
        out.diagnostics.personal_spaces.len()
    );
    for mk in &m.markers[1..] {
        assert_eq!(mk.header.frame_id, "map");
        for p in &mk.points {
            assert!(p.x.is_finite() && p.y.is_finite());
        }
    }
    if let Some(lines) = m.markers.iter().find(|m| m.ns == "constraint_lines") {
        assert_eq!(
            lines.points.len(),
            2 * out.diagnostics.constraint_lines.len()
        );
        assert_eq!(lines.colors.len(), lines.points.len());
    }
}
