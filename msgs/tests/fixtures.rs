//! Byte-exact CDR against rosbags' ROS 2 Jazzy typestore.
//!
//! `msgs/tools/make_fixtures.py` wrote `tests/fixtures/*.cdr` with rosbags; here the same
//! values are built in Rust (the generated cases by `common::pattern`, the typical ones by
//! hand below), serialized with `folla_msgs::cdr::to_vec` and compared byte for byte, and
//! rosbags' bytes are decoded back to equal values.

mod common;

use std::collections::BTreeSet;
use std::fmt::Debug;

use common::pattern::{generate, GENERATED_CASES};
use common::{all_fixtures, fixture_name, read_fixture};
use folla_msgs::builtin_interfaces::{Duration, Time};
use folla_msgs::folla_msgs::{Obstacle, ObstacleArray, Replan, ReplanRequest, ReplanResponse};
use folla_msgs::geometry_msgs::*;
use folla_msgs::nav_msgs::{MapMetaData, OccupancyGrid, Odometry, Path};
use folla_msgs::point_cloud::{xyzi_cloud, CloudPoint};
use folla_msgs::rosgraph_msgs::Clock;
use folla_msgs::sensor_msgs::{CompressedImage, LaserScan, PointCloud2};
use folla_msgs::std_msgs::{ColorRGBA, Header};
use folla_msgs::tf2_msgs::TFMessage;
use folla_msgs::visualization_msgs::{Marker, MarkerArray, MeshFile};
use folla_msgs::{cdr, RosMessage, RosService};
use serde::de::DeserializeOwned;
use serde::Serialize;

fn assert_same_bytes(name: &str, ours: &[u8], rosbags: &[u8]) {
    if ours != rosbags {
        let at = ours
            .iter()
            .zip(rosbags)
            .position(|(a, b)| a != b)
            .unwrap_or(ours.len().min(rosbags.len()));
        let lo = at.saturating_sub(8);
        panic!(
            "{name}: CDR differs from rosbags at byte {at} (ours {} bytes, rosbags {} bytes)\n ours   [{lo}..]: {:02x?}\n rosbags[{lo}..]: {:02x?}",
            ours.len(),
            rosbags.len(),
            &ours[lo..(at + 8).min(ours.len())],
            &rosbags[lo..(at + 8).min(rosbags.len())],
        );
    }
}

/// Encodes `value`, compares with the fixture, decodes the fixture and checks it equals
/// `value` (bit for bit: the decoded value re-encodes to the same bytes, and compares equal
/// with `==` when `value` has no NaN). Returns the fixture's file name.
fn check<T>(ros_type: &str, case: &str, value: &T) -> String
where
    T: Serialize + DeserializeOwned + Debug + PartialEq,
{
    let name = fixture_name(ros_type, case);
    let rosbags = read_fixture(&name);
    let ours = cdr::to_vec(value).unwrap();
    assert_same_bytes(&name, &ours, &rosbags);
    let back: T = cdr::from_slice(&rosbags).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_same_bytes(
        &format!("{name} (decoded, re-encoded)"),
        &cdr::to_vec(&back).unwrap(),
        &rosbags,
    );
    #[allow(clippy::eq_op)]
    let nan_free = value == value;
    if nan_free {
        assert_eq!(&back, value, "{name}: decoded value differs");
    }
    name
}

fn schema() -> serde_json::Value {
    let path = common::fixtures_dir().join("schema.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn run_generated() -> BTreeSet<String> {
    let schema = schema();
    let mut names = BTreeSet::new();
    macro_rules! one {
        ($ros:literal, $ty:ty) => {{
            for case in GENERATED_CASES {
                let (value, structs) = generate::<$ty>(case);
                names.insert(check::<$ty>($ros, case, &value));
                // Field names and order of the Rust struct are those of the .msg file.
                let expected: Vec<&str> = schema[$ros]
                    .as_array()
                    .unwrap_or_else(|| panic!("{} missing in schema.json", $ros))
                    .iter()
                    .map(|f| f[0].as_str().unwrap())
                    .collect();
                assert_eq!(structs[0].1, expected.as_slice(), "{} field names", $ros);
            }
        }};
    }
    for_each_type!(one);
    names
}

#[test]
fn generated_cases_match_rosbags_byte_for_byte() {
    let names = run_generated();
    assert_eq!(names.len(), 46 * GENERATED_CASES.len());
}

fn header(sec: i32, nanosec: u32, frame: &str) -> Header {
    Header {
        stamp: Time { sec, nanosec },
        frame_id: frame.into(),
    }
}

fn pose(x: f64, y: f64, q: Quaternion) -> Pose {
    Pose {
        position: Point::new(x, y, 0.0),
        orientation: q,
    }
}

const YAW_45: Quaternion = Quaternion {
    x: 0.0,
    y: 0.0,
    z: 0.3826834323650898,
    w: 0.9238795325112867,
};

fn path_poses(n: usize) -> Vec<PoseStamped> {
    (0..n)
        .map(|i| PoseStamped {
            header: header((i / 10) as i32, (i % 10) as u32 * 100_000_000, "map"),
            pose: pose(0.5 + i as f64 * 0.05, 2.0, Quaternion::IDENTITY),
        })
        .collect()
}

/// The hand-written cases of `make_fixtures.py::typical_cases`, built the same way.
fn run_typical() -> BTreeSet<String> {
    let mut names = BTreeSet::new();

    let mut ranges: Vec<f32> = (0..811)
        .map(|i| (1.0 + (i % 100) as f64 * 0.05) as f32)
        .collect();
    ranges[10] = f32::INFINITY;
    ranges[20] = f32::NAN;
    ranges[30] = 0.01;
    let scan = LaserScan {
        header: header(1765620000, 123456789, "laser_front"),
        angle_min: -2.356194490192345_f64 as f32,
        angle_max: 2.356194490192345_f64 as f32,
        angle_increment: 0.005817764173314432_f64 as f32,
        time_increment: 0.0000205_f64 as f32,
        scan_time: 0.0666_f64 as f32,
        range_min: 0.05_f64 as f32,
        range_max: 10.0,
        ranges,
        intensities: vec![],
    };
    names.insert(check("sensor_msgs/msg/LaserScan", "typical_tim561", &scan));

    let points: Vec<CloudPoint> = (0..1600)
        .map(|i| CloudPoint {
            x: i as f64 * 0.01,
            y: -(i as f64 * 0.02),
            z: 0.0,
            intensity: (i % 256) as f64,
        })
        .collect();
    let cloud: PointCloud2 = xyzi_cloud(header(1765620000, 5, "base_link"), &points);
    names.insert(check(
        "sensor_msgs/msg/PointCloud2",
        "typical_xyzi_1600",
        &cloud,
    ));

    let tf = |parent: &str, child: &str, t: Vector3, q: Quaternion| TransformStamped {
        header: header(0, 0, parent),
        child_frame_id: child.into(),
        transform: Transform {
            translation: t,
            rotation: q,
        },
    };
    let statics = TFMessage {
        transforms: vec![
            tf("map", "odom", Vector3::default(), Quaternion::IDENTITY),
            tf(
                "base_link",
                "laser_front",
                Vector3::new(0.35, 0.0, 0.3),
                Quaternion::IDENTITY,
            ),
            tf(
                "base_link",
                "laser_rear",
                Vector3::new(-0.45, 0.0, 0.3),
                Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 1.0,
                    w: 0.0,
                },
            ),
        ],
    };
    names.insert(check("tf2_msgs/msg/TFMessage", "typical_static", &statics));

    let ob = |id, x, y, vx, vy, radius| Obstacle {
        id,
        position: Point::new(x, y, 0.0),
        velocity: Vector3::new(vx, vy, 0.0),
        radius,
    };
    let obstacles = ObstacleArray {
        header: header(12, 500_000_000, "map"),
        obstacles: vec![
            ob(1, 3.0, 1.5, 0.1, 0.0, 0.3),
            ob(7, 3.0, 2.5, -0.4, 0.05, 0.35),
            ob(u32::MAX, -1.0, 0.0, 0.0, 0.0, 0.25),
        ],
    };
    names.insert(check(
        "folla_msgs/msg/ObstacleArray",
        "typical_three",
        &obstacles,
    ));

    let path = Path {
        header: header(3, 0, "map"),
        poses: path_poses(200),
    };
    names.insert(check("nav_msgs/msg/Path", "typical_200", &path));

    let req = ReplanRequest {
        reason: "tracking_error".into(),
        tracking_error: 1.25,
    };
    names.insert(check(
        "folla_msgs/srv/Replan_Request",
        "typical_tracking",
        &req,
    ));
    let resp = ReplanResponse {
        success: true,
        message: "replanned ✓".into(),
        trajectory: Path {
            header: header(3, 0, "map"),
            poses: path_poses(3),
        },
    };
    names.insert(check("folla_msgs/srv/Replan_Response", "typical_ok", &resp));

    let grid = OccupancyGrid {
        header: header(0, 0, "map"),
        info: MapMetaData {
            map_load_time: Time::default(),
            resolution: 0.05_f64 as f32,
            width: 20,
            height: 10,
            origin: Pose {
                position: Point::new(-0.5, -0.25, 0.0),
                orientation: Quaternion::IDENTITY,
            },
        },
        data: (0..200)
            .map(|i| {
                if i % 7 == 0 {
                    -1
                } else if i % 5 == 0 {
                    100
                } else {
                    0
                }
            })
            .collect(),
    };
    names.insert(check("nav_msgs/msg/OccupancyGrid", "typical_20x10", &grid));

    let mut cov = [0.0; 36];
    for i in 0..6 {
        cov[i * 7] = 0.01 * (i + 1) as f64;
    }
    let odom = Odometry {
        header: header(100, 20_000_000, "odom"),
        child_frame_id: "base_link".into(),
        pose: PoseWithCovariance {
            pose: pose(1.0, 2.0, YAW_45),
            covariance: cov,
        },
        twist: TwistWithCovariance {
            twist: Twist {
                linear: Vector3::new(0.8, 0.0, 0.0),
                angular: Vector3::new(0.0, 0.0, -0.3),
            },
            covariance: cov,
        },
    };
    names.insert(check("nav_msgs/msg/Odometry", "typical", &odom));

    let marker = |ns: &str, id, type_, action, scale, color, points, text: &str| Marker {
        header: header(12, 500_000_000, "map"),
        ns: ns.into(),
        id,
        type_,
        action,
        pose: Pose::default(),
        scale,
        color,
        lifetime: Duration {
            sec: 0,
            nanosec: 200_000_000,
        },
        frame_locked: false,
        points,
        colors: vec![],
        texture_resource: String::new(),
        texture: CompressedImage::default(),
        uv_coordinates: vec![],
        text: text.into(),
        mesh_resource: String::new(),
        mesh_file: MeshFile::default(),
        mesh_use_embedded_materials: false,
    };
    let markers = MarkerArray {
        markers: vec![
            marker(
                "",
                0,
                Marker::ARROW,
                Marker::DELETEALL,
                Vector3::default(),
                ColorRGBA::default(),
                vec![],
                "",
            ),
            marker(
                "obstacles",
                1,
                Marker::SPHERE_LIST,
                Marker::ADD,
                Vector3::new(0.6, 0.6, 0.1),
                ColorRGBA::new(1.0, 0.5, 0.0, 0.8),
                vec![Point::new(3.0, 1.5, 0.0), Point::new(3.0, 2.5, 0.0)],
                "",
            ),
            marker(
                "labels",
                2,
                Marker::TEXT_VIEW_FACING,
                Marker::ADD,
                Vector3::new(0.0, 0.0, 0.3),
                ColorRGBA::new(1.0, 1.0, 1.0, 1.0),
                vec![],
                "Fußgänger 1",
            ),
        ],
    };
    // The DELETEALL marker's header is the shared one (12.5 s, map) in both languages.
    names.insert(check(
        "visualization_msgs/msg/MarkerArray",
        "typical",
        &markers,
    ));

    let clock = Clock {
        clock: Time {
            sec: 1765620000,
            nanosec: 5,
        },
    };
    names.insert(check("rosgraph_msgs/msg/Clock", "typical", &clock));
    let goal = PoseStamped {
        header: header(0, 0, "map"),
        pose: pose(7.0, 2.0, YAW_45),
    };
    names.insert(check(
        "geometry_msgs/msg/PoseStamped",
        "typical_goal",
        &goal,
    ));
    let cmd = Twist {
        linear: Vector3::new(0.8, 0.0, 0.0),
        angular: Vector3::new(0.0, 0.0, -0.3),
    };
    names.insert(check("geometry_msgs/msg/Twist", "typical_cmd", &cmd));
    names
}

#[test]
fn typical_cases_match_rosbags_byte_for_byte() {
    assert_eq!(run_typical().len(), 13);
}

#[test]
fn every_fixture_file_is_checked() {
    let mut checked = run_generated();
    checked.extend(run_typical());
    let on_disk: BTreeSet<String> = all_fixtures().into_iter().collect();
    assert_eq!(on_disk, checked, "fixtures on disk vs fixtures checked");
}

#[test]
fn type_names_are_the_ros_and_dds_names() {
    macro_rules! named {
        ($ros:literal, $ty:ty) => {{
            let mut parts = $ros.split('/');
            let (pkg, name) = (parts.next().unwrap(), parts.nth(1).unwrap());
            assert_eq!(<$ty as RosMessage>::ros_type_name(), $ros);
            assert_eq!(
                <$ty as RosMessage>::dds_type_name(),
                format!("{pkg}::msg::dds_::{name}_")
            );
        }};
    }
    for_each_message!(named);
    assert_eq!(
        LaserScan::dds_type_name(),
        "sensor_msgs::msg::dds_::LaserScan_"
    );
    assert_eq!(Replan::ros_type_name(), "folla_msgs/srv/Replan");
    assert_eq!(
        Replan::dds_request_type_name(),
        "folla_msgs::srv::dds_::Replan_Request_"
    );
    assert_eq!(
        Replan::dds_response_type_name(),
        "folla_msgs::srv::dds_::Replan_Response_"
    );
}
