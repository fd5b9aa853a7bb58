//! The helper modules: point_cloud, laser_scan, quaternion, time.

use std::f64::consts::PI;

use folla_msgs::laser_scan::{expected_ray_count, scan_to_points, LaserScanError};
use folla_msgs::point_cloud::{read_points, xyzi_cloud, CloudPoint, CloudReader, PointCloudError};
use folla_msgs::quaternion::{from_yaw, to_yaw};
use folla_msgs::sensor_msgs::{LaserScan, PointCloud2, PointField};
use folla_msgs::std_msgs::Header;
use folla_msgs::{geometry_msgs::Quaternion, Duration, Time};

// ------------------------------------------------------------------ point_cloud

fn pts() -> Vec<CloudPoint> {
    vec![
        CloudPoint {
            x: 1.5,
            y: -2.25,
            z: 0.125,
            intensity: 200.0,
        },
        CloudPoint {
            x: -3.0,
            y: 4.0,
            z: 0.0,
            intensity: 0.0,
        },
        CloudPoint {
            x: 0.1,
            y: 0.2,
            z: -0.3,
            intensity: 7.0,
        },
        CloudPoint {
            x: 10.0,
            y: 0.0,
            z: 1.0,
            intensity: 65535.0,
        },
    ]
}

/// A 2×2 cloud, fields in a scrambled order with gaps, float64 x, uint16 intensity and
/// 8 bytes of padding at the end of every row.
fn scrambled_cloud(big_endian: bool) -> PointCloud2 {
    let point_step = 32u32;
    let row_step = 2 * point_step + 8;
    let mut data = vec![0xAAu8; (row_step * 2) as usize];
    for (i, p) in pts().iter().enumerate() {
        let base = (i / 2) * row_step as usize + (i % 2) * point_step as usize;
        let mut put =
            |off: usize, b: &[u8]| data[base + off..base + off + b.len()].copy_from_slice(b);
        if big_endian {
            put(2, &(p.intensity as u16).to_be_bytes());
            put(4, &(p.z as f32).to_be_bytes());
            put(12, &(p.y as f32).to_be_bytes());
            put(20, &p.x.to_be_bytes());
        } else {
            put(2, &(p.intensity as u16).to_le_bytes());
            put(4, &(p.z as f32).to_le_bytes());
            put(12, &(p.y as f32).to_le_bytes());
            put(20, &p.x.to_le_bytes());
        }
    }
    PointCloud2 {
        header: Header::default(),
        height: 2,
        width: 2,
        fields: vec![
            PointField::new("intensity", 2, PointField::UINT16, 1),
            PointField::new("rgb", 8, PointField::UINT32, 1),
            PointField::new("z", 4, PointField::FLOAT32, 1),
            PointField::new("y", 12, PointField::FLOAT32, 1),
            PointField::new("x", 20, PointField::FLOAT64, 1),
        ],
        is_bigendian: big_endian,
        point_step,
        row_step,
        data,
        is_dense: true,
    }
}

fn f32_rounded(p: &CloudPoint) -> CloudPoint {
    CloudPoint {
        x: p.x as f32 as f64,
        y: p.y as f32 as f64,
        z: p.z as f32 as f64,
        intensity: p.intensity as f32 as f64,
    }
}

#[test]
fn cloud_fields_are_found_by_name_offset_and_datatype() {
    let read = read_points(&scrambled_cloud(false)).unwrap();
    let want: Vec<CloudPoint> = pts()
        .iter()
        .map(|p| CloudPoint {
            x: p.x,
            ..f32_rounded(p)
        })
        .collect();
    assert_eq!(read, want);
}

#[test]
fn big_endian_cloud_reads_the_same() {
    let le = read_points(&scrambled_cloud(false)).unwrap();
    let be = read_points(&scrambled_cloud(true)).unwrap();
    assert_eq!(be, le);
    // Read as the wrong byte order, the values differ (the flag is honoured).
    let mut lying = scrambled_cloud(true);
    lying.is_bigendian = false;
    assert_ne!(read_points(&lying).unwrap(), le);
}

#[test]
fn truncated_or_padded_cloud_data_is_rejected() {
    let mut c = xyzi_cloud(Header::default(), &pts());
    c.data.pop();
    assert_eq!(
        read_points(&c),
        Err(PointCloudError::DataLength {
            expected: 64,
            actual: 63
        })
    );
    c.data.extend([0, 0]);
    assert_eq!(
        read_points(&c),
        Err(PointCloudError::DataLength {
            expected: 64,
            actual: 65
        })
    );
    let mut c = xyzi_cloud(Header::default(), &pts());
    c.row_step = 60;
    assert!(matches!(
        read_points(&c),
        Err(PointCloudError::RowStepTooSmall { row_step: 60, .. })
    ));
}

#[test]
fn missing_bad_or_overflowing_fields_are_typed_errors() {
    let mut c = xyzi_cloud(Header::default(), &pts());
    c.fields.retain(|f| f.name != "y");
    assert_eq!(
        read_points(&c),
        Err(PointCloudError::MissingField { name: "y".into() })
    );

    let mut c = xyzi_cloud(Header::default(), &pts());
    c.fields[0].datatype = 9;
    assert_eq!(
        read_points(&c),
        Err(PointCloudError::UnknownDatatype {
            name: "x".into(),
            datatype: 9
        })
    );

    let mut c = xyzi_cloud(Header::default(), &pts());
    c.fields[1].offset = 14; // 14 + 4 > point_step 16
    assert!(matches!(
        read_points(&c),
        Err(PointCloudError::FieldOutsidePoint { offset: 14, .. })
    ));

    // z and intensity are optional.
    let mut c = xyzi_cloud(Header::default(), &pts());
    c.fields.retain(|f| f.name == "x" || f.name == "y");
    let read = read_points(&c).unwrap();
    assert_eq!(
        read[0],
        CloudPoint {
            x: 1.5,
            y: -2.25,
            z: 0.0,
            intensity: 0.0
        }
    );
}

#[test]
fn xyzi_builder_has_the_contract_layout_and_round_trips() {
    let c = xyzi_cloud(Header::default(), &pts());
    assert_eq!(
        (c.height, c.width, c.point_step, c.row_step),
        (1, 4, 16, 64)
    );
    let names: Vec<(&str, u32, u8)> = c
        .fields
        .iter()
        .map(|f| (f.name.as_str(), f.offset, f.datatype))
        .collect();
    assert_eq!(
        names,
        [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 12, 7)]
    );
    assert!(c.fields.iter().all(|f| f.count == 1));
    assert!(!c.is_bigendian && c.is_dense);
    let want: Vec<CloudPoint> = pts().iter().map(f32_rounded).collect();
    assert_eq!(read_points(&c).unwrap(), want);

    let mut with_nan = pts();
    with_nan[1].x = f64::NAN;
    assert!(!xyzi_cloud(Header::default(), &with_nan).is_dense);
    let empty = xyzi_cloud(Header::default(), &[]);
    assert_eq!(read_points(&empty).unwrap(), vec![]);
}

#[test]
fn integer_fields_read_with_sign_and_width() {
    let data = [0xFFu8, 0xFF, 0x80, 0x00, 0xFE, 0xFF, 0xFF, 0xFF];
    let c = PointCloud2 {
        height: 1,
        width: 1,
        fields: vec![
            PointField::new("a", 0, PointField::INT8, 1),
            PointField::new("b", 1, PointField::UINT8, 1),
            PointField::new("c", 2, PointField::INT16, 1),
            PointField::new("d", 4, PointField::INT32, 1),
            PointField::new("e", 4, PointField::UINT32, 1),
        ],
        point_step: 8,
        row_step: 8,
        data: data.to_vec(),
        ..PointCloud2::default()
    };
    let r = CloudReader::new(&c).unwrap();
    let v = |n: &str| r.field_values(n).unwrap()[0];
    assert_eq!(
        (v("a"), v("b"), v("c"), v("d"), v("e")),
        (-1.0, 255.0, 128.0, -2.0, 4294967294.0)
    );
}

// ------------------------------------------------------------------ laser_scan

/// A TiM561-like scan: 811 rays over 270°.
fn tim561(ranges: Vec<f32>) -> LaserScan {
    let half = 135f64.to_radians();
    LaserScan {
        angle_min: -half as f32,
        angle_max: half as f32,
        angle_increment: (2.0 * half / 810.0) as f32,
        range_min: 0.05,
        range_max: 10.0,
        ranges,
        ..LaserScan::default()
    }
}

#[test]
fn scan_points_skip_invalid_ranges_and_keep_ray_geometry() {
    let mut ranges = vec![2.0f32; 811];
    ranges[1] = f32::NAN;
    ranges[2] = f32::INFINITY;
    ranges[3] = f32::NEG_INFINITY;
    ranges[4] = 0.01; // < range_min
    ranges[5] = 12.0; // > range_max
    ranges[405] = 3.0; // straight ahead
    let scan = tim561(ranges);
    let p = scan_to_points(&scan).unwrap();
    assert_eq!(p.len(), 811 - 5);
    assert_eq!(p[0].index, 0);
    assert_eq!(p[1].index, 6);
    let first = p[0];
    assert!((first.angle + 135f64.to_radians()).abs() < 1e-6);
    assert!((first.x - 2.0 * first.angle.cos()).abs() < 1e-12);
    assert!((first.y - 2.0 * first.angle.sin()).abs() < 1e-12);
    let ahead = p.iter().find(|q| q.index == 405).unwrap();
    assert!(ahead.angle.abs() < 1e-5, "ray 405 at {}", ahead.angle);
    assert!((ahead.x - 3.0).abs() < 1e-4 && ahead.y.abs() < 1e-4);
    let last = p.last().unwrap();
    assert_eq!(last.index, 810);
    assert!((last.angle - 135f64.to_radians()).abs() < 1e-5);
    // Range bounds are inclusive.
    let mut edge = tim561(vec![0.05; 811]);
    edge.ranges[0] = 10.0;
    assert_eq!(scan_to_points(&edge).unwrap().len(), 811);
}

#[test]
fn scan_with_wrong_range_count_is_an_error() {
    assert_eq!(
        scan_to_points(&tim561(vec![1.0; 810])),
        Err(LaserScanError::RangeCount {
            expected: 811,
            actual: 810
        })
    );
    assert_eq!(
        scan_to_points(&tim561(vec![1.0; 812])),
        Err(LaserScanError::RangeCount {
            expected: 811,
            actual: 812
        })
    );
    assert_eq!(expected_ray_count(&tim561(vec![])), Ok(811));
}

#[test]
fn scan_angle_faults_and_reverse_scans() {
    let mut s = tim561(vec![1.0; 811]);
    s.angle_increment = 0.0;
    assert!(matches!(
        scan_to_points(&s),
        Err(LaserScanError::BadAngles { .. })
    ));
    s.angle_increment = f32::NAN;
    assert!(matches!(
        scan_to_points(&s),
        Err(LaserScanError::BadAngles { .. })
    ));
    let mut s = tim561(vec![1.0; 811]);
    s.angle_increment = -s.angle_increment;
    assert!(matches!(
        scan_to_points(&s),
        Err(LaserScanError::BadAngles { .. })
    ));
    // A scan sweeping clockwise (max < min, negative increment) is valid.
    let mut rev = tim561(vec![1.0; 811]);
    std::mem::swap(&mut rev.angle_min, &mut rev.angle_max);
    rev.angle_increment = -rev.angle_increment;
    let p = scan_to_points(&rev).unwrap();
    assert!(p[0].angle > 2.3 && p[810].angle < -2.3);
    // One ray, zero span.
    let one = LaserScan {
        range_max: 5.0,
        ranges: vec![1.0],
        ..LaserScan::default()
    };
    assert_eq!(scan_to_points(&one).unwrap().len(), 1);
}

// ------------------------------------------------------------------ quaternion

fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * PI);
    d.min(2.0 * PI - d)
}

#[test]
fn quaternion_yaw_round_trips_including_plus_minus_pi() {
    for i in -200..=200 {
        let yaw = i as f64 * PI / 200.0;
        let q = from_yaw(yaw);
        let n = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
        assert!((n - 1.0).abs() < 1e-15);
        let back = to_yaw(&q);
        assert!(
            angle_diff(back, yaw) < 1e-12,
            "yaw {yaw} came back as {back}"
        );
        assert!(back > -PI && back <= PI);
    }
    assert!((to_yaw(&from_yaw(PI)) - PI).abs() < 1e-12);
    assert!(angle_diff(to_yaw(&from_yaw(-PI)), PI) < 1e-12);
    // Exactly on the cut: reported as +π.
    assert_eq!(
        to_yaw(&Quaternion {
            x: 0.0,
            y: 0.0,
            z: 1.0,
            w: -0.0
        }),
        PI
    );
    assert_eq!(
        to_yaw(&Quaternion {
            x: 0.0,
            y: 0.0,
            z: -1.0,
            w: 0.0
        }),
        PI
    );
}

#[test]
fn yaw_ignores_sign_and_scale_of_the_quaternion() {
    let q = from_yaw(2.5);
    let neg = Quaternion {
        x: -q.x,
        y: -q.y,
        z: -q.z,
        w: -q.w,
    };
    let big = Quaternion {
        x: 3.0 * q.x,
        y: 3.0 * q.y,
        z: 3.0 * q.z,
        w: 3.0 * q.w,
    };
    assert!((to_yaw(&neg) - 2.5).abs() < 1e-12);
    assert!((to_yaw(&big) - 2.5).abs() < 1e-12);
    assert_eq!(
        to_yaw(&Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 0.0
        }),
        0.0
    );
    assert_eq!(to_yaw(&Quaternion::default()), 0.0);
    // A pure roll of 180° has no yaw.
    let flipped = Quaternion {
        x: 1.0,
        y: 0.0,
        z: 0.0,
        w: 0.0,
    };
    assert_eq!(to_yaw(&flipped), 0.0);
}

// ------------------------------------------------------------------ time

#[test]
fn negative_times_have_positive_nanoseconds() {
    let t = Time::from_seconds(-0.25);
    assert_eq!(
        t,
        Time {
            sec: -1,
            nanosec: 750_000_000
        }
    );
    assert_eq!(t.as_seconds(), -0.25);
    assert_eq!(t.as_nanos(), -250_000_000);
    assert_eq!(
        Time::from_nanos(-1),
        Time {
            sec: -1,
            nanosec: 999_999_999
        }
    );
    assert_eq!(
        Duration::from_seconds(-1.5),
        Duration {
            sec: -2,
            nanosec: 500_000_000
        }
    );
    assert_eq!(Duration::from_seconds(-1.5).as_seconds(), -1.5);
}

#[test]
fn nanoseconds_are_normalised_and_rounded() {
    assert_eq!(
        Time::new(1, 1_500_000_000),
        Time {
            sec: 2,
            nanosec: 500_000_000
        }
    );
    assert_eq!(
        Time {
            sec: 1,
            nanosec: 2_000_000_000
        }
        .normalized(),
        Time { sec: 3, nanosec: 0 }
    );
    assert_eq!(
        Time::from_seconds(1.9999999999),
        Time { sec: 2, nanosec: 0 }
    );
    assert_eq!(
        Time::from_seconds(12.5),
        Time {
            sec: 12,
            nanosec: 500_000_000
        }
    );
    assert_eq!(Time::from_seconds(1_765_620_000.123_456_7).sec, 1765620000);
    let t = Time {
        sec: 1765620000,
        nanosec: 123_456_789,
    };
    assert_eq!(Time::from_nanos(t.as_nanos()), t);
    assert!((t.as_seconds() - 1_765_620_000.123_456_7).abs() < 1e-6);
}

#[test]
fn time_arithmetic_and_saturation() {
    let t = Time::from_seconds(10.0);
    let later = t + Duration::from_seconds(0.75);
    assert_eq!(
        later,
        Time {
            sec: 10,
            nanosec: 750_000_000
        }
    );
    assert_eq!(
        later.since(t),
        Duration {
            sec: 0,
            nanosec: 750_000_000
        }
    );
    assert_eq!(
        t.since(later),
        Duration {
            sec: -1,
            nanosec: 250_000_000
        }
    );
    assert_eq!(
        Time::from_seconds(f64::INFINITY),
        Time {
            sec: i32::MAX,
            nanosec: 999_999_999
        }
    );
    assert_eq!(
        Time::from_seconds(-1e300),
        Time {
            sec: i32::MIN,
            nanosec: 0
        }
    );
    assert_eq!(Time::from_seconds(f64::NAN), Time::default());
    assert_eq!(
        Duration::from(std::time::Duration::from_millis(2500)),
        Duration {
            sec: 2,
            nanosec: 500_000_000
        }
    );
    assert!(
        Time {
            sec: -1,
            nanosec: 999_999_999
        } < Time { sec: 0, nanosec: 0 }
    );
}

#[test]
fn planar_pose_helpers() {
    use folla_msgs::geometry_msgs::Pose;
    let p = Pose::from_xy_yaw(1.0, -2.0, -3.0);
    assert_eq!((p.position.x, p.position.y, p.position.z), (1.0, -2.0, 0.0));
    assert!((p.orientation.yaw() + 3.0).abs() < 1e-12);
    assert_eq!(Quaternion::from_yaw(0.0), Quaternion::IDENTITY);
}
