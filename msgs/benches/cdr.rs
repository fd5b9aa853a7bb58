//! CDR encode/decode of the big messages, and the PointCloud2 / LaserScan helpers.
//!
//! `cargo bench -p folla_msgs --bench cdr`

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use folla_msgs::cdr;
use folla_msgs::laser_scan::scan_to_points;
use folla_msgs::point_cloud::{read_points, xyzi_cloud, CloudPoint};
use folla_msgs::sensor_msgs::{LaserScan, PointCloud2};
use folla_msgs::std_msgs::Header;

fn scan() -> LaserScan {
    let half = 135f64.to_radians();
    LaserScan {
        header: Header::new(Default::default(), "laser_front"),
        angle_min: -half as f32,
        angle_max: half as f32,
        angle_increment: (2.0 * half / 810.0) as f32,
        range_min: 0.05,
        range_max: 10.0,
        ranges: (0..811).map(|i| 1.0 + (i % 100) as f32 * 0.05).collect(),
        intensities: vec![100.0; 811],
        ..LaserScan::default()
    }
}

fn cloud() -> PointCloud2 {
    let pts: Vec<CloudPoint> = (0..1622)
        .map(|i| CloudPoint {
            x: i as f64 * 0.01,
            y: -(i as f64) * 0.02,
            z: 0.0,
            intensity: 1.0,
        })
        .collect();
    xyzi_cloud(Header::new(Default::default(), "base_link"), &pts)
}

fn benches(c: &mut Criterion) {
    let s = scan();
    let s_bytes = cdr::to_vec(&s).unwrap();
    c.bench_function("laser_scan_811/encode", |b| {
        b.iter(|| cdr::to_vec(black_box(&s)).unwrap())
    });
    c.bench_function("laser_scan_811/decode", |b| {
        b.iter(|| cdr::from_slice::<LaserScan>(black_box(&s_bytes)).unwrap())
    });
    c.bench_function("laser_scan_811/to_points", |b| {
        b.iter(|| scan_to_points(black_box(&s)).unwrap())
    });
    let pc = cloud();
    let pc_bytes = cdr::to_vec(&pc).unwrap();
    c.bench_function("point_cloud_1622/encode", |b| {
        b.iter(|| cdr::to_vec(black_box(&pc)).unwrap())
    });
    c.bench_function("point_cloud_1622/decode", |b| {
        b.iter(|| cdr::from_slice::<PointCloud2>(black_box(&pc_bytes)).unwrap())
    });
    c.bench_function("point_cloud_1622/read_points", |b| {
        b.iter(|| read_points(black_box(&pc)).unwrap())
    });
}

criterion_group! {
    name = group;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1));
    targets = benches
}
criterion_main!(group);
