//! The ROS 2 interface package `msgs/ros/folla_msgs` is complete and matches docs/interfaces.md.
//! (Its `.msg`/`.srv` files are also what `make_fixtures.py` registers with rosbags, so the
//! fixtures tie them to the Rust structs byte for byte.)

use std::path::PathBuf;

fn pkg_file(rel: &str) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("ros/folla_msgs")
        .join(rel);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Field lines (type, name) of a .msg text, comments and blank lines dropped.
fn fields(text: &str) -> Vec<(String, String)> {
    text.lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .filter(|l| !l.is_empty())
        .map(|l| {
            let mut it = l.split_whitespace();
            (it.next().unwrap().to_owned(), it.next().unwrap().to_owned())
        })
        .collect()
}

fn owned(v: &[(&str, &str)]) -> Vec<(String, String)> {
    v.iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect()
}

#[test]
fn msg_and_srv_files_have_the_contract_fields() {
    assert_eq!(
        fields(&pkg_file("msg/Obstacle.msg")),
        owned(&[
            ("uint32", "id"),
            ("geometry_msgs/Point", "position"),
            ("geometry_msgs/Vector3", "velocity"),
            ("float64", "radius"),
        ])
    );
    assert_eq!(
        fields(&pkg_file("msg/ObstacleArray.msg")),
        owned(&[("std_msgs/Header", "header"), ("Obstacle[]", "obstacles")])
    );
    let srv = pkg_file("srv/Replan.srv");
    let (req, resp) = srv.split_once("\n---\n").expect("--- separator");
    assert_eq!(
        fields(req),
        owned(&[("string", "reason"), ("float64", "tracking_error")])
    );
    assert_eq!(
        fields(resp),
        owned(&[
            ("bool", "success"),
            ("string", "message"),
            ("nav_msgs/Path", "trajectory")
        ])
    );
    // The comments of docs/interfaces.md ("Messages") are kept.
    assert!(pkg_file("msg/Obstacle.msg").contains("# track id, stable while the track lives"));
    assert!(srv.contains("# m; 0 when not triggered by tracking error"));
}

#[test]
fn package_builds_its_interfaces_with_rosidl() {
    let xml = pkg_file("package.xml");
    for needle in [
        "<package format=\"3\">",
        "<name>folla_msgs</name>",
        "<buildtool_depend>rosidl_default_generators</buildtool_depend>",
        "<exec_depend>rosidl_default_runtime</exec_depend>",
        "<member_of_group>rosidl_interface_packages</member_of_group>",
        "<depend>builtin_interfaces</depend>",
        "<depend>geometry_msgs</depend>",
        "<depend>nav_msgs</depend>",
        "<depend>std_msgs</depend>",
        "<build_type>ament_cmake</build_type>",
    ] {
        assert!(xml.contains(needle), "package.xml lacks {needle}");
    }
    let cmake = pkg_file("CMakeLists.txt");
    for needle in [
        "project(folla_msgs)",
        "rosidl_generate_interfaces(${PROJECT_NAME}",
        "\"msg/InputRecord.msg\"",
        "\"msg/Obstacle.msg\"",
        "\"msg/ObstacleArray.msg\"",
        "\"srv/Replan.srv\"",
        "DEPENDENCIES builtin_interfaces geometry_msgs nav_msgs std_msgs",
        "ament_package()",
    ] {
        assert!(cmake.contains(needle), "CMakeLists.txt lacks {needle}");
    }
}
