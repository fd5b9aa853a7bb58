//! The `/wheelchair_sim` node core, without DDS: start outputs, stamps and frames, the order
//! of the scans, `/cmd_vel` handling and the end of the run.

use folla_msgs::geometry_msgs::{Twist, TwistStamped, Vector3};
use folla_msgs::std_msgs::Header;
use folla_msgs::Time;
use folla_ros::core::Level;
use folla_sim::node::{SCAN_FRONT, SCAN_REAR};
use folla_sim::{EndReason, Scenario, SimInput, SimNode, SimOutput, SimParams};

const HALL: &str = "\
name: hall
world: {bounds: [0.0, 0.0, 10.0, 5.0]}
wheelchair: {start: [1.0, 2.5, 0.0], goal: [8.0, 2.5]}
pedestrians:
  model: constant_velocity
  list:
    - {position: [6.0, 1.0], velocity: [0.1, 0.0], radius: 0.3}
duration: 30.0
seed: 4
";

fn scenario(duration: f64) -> Scenario {
    let yaml = HALL.replace("duration: 30.0", &format!("duration: {duration}"));
    Scenario::from_yaml_str(&yaml, "hall.yaml").expect("test scenario parses")
}

fn node() -> SimNode {
    SimNode::new(&scenario(30.0), SimParams::default()).expect("default parameters are valid")
}

fn advance(t: f64) -> SimInput {
    SimInput::Advance(Time::from_seconds(t))
}

fn cmd(v: f64, w: f64) -> Twist {
    Twist {
        linear: Vector3::new(v, 0.0, 0.0),
        angular: Vector3::new(0.0, 0.0, w),
    }
}

fn warnings(out: &[SimOutput]) -> Vec<String> {
    out.iter()
        .filter_map(|o| match o {
            SimOutput::Log(e) if e.level == Level::Warn => Some(e.message.clone()),
            _ => None,
        })
        .collect()
}

/// Messages only (no logs): what the binary publishes.
fn is_message(o: &SimOutput) -> bool {
    !matches!(
        o,
        SimOutput::Log(_) | SimOutput::Ended { .. } | SimOutput::Report(_)
    )
}

#[test]
fn map_and_tf_static_come_first_once_stamped_zero() {
    let mut n = node();
    let out = n.handle(advance(0.0));
    let SimOutput::TfStatic(tf) = &out[0] else {
        panic!("first output {:?}", out[0]);
    };
    let frames: Vec<(&str, &str)> = tf
        .transforms
        .iter()
        .map(|t| (t.header.frame_id.as_str(), t.child_frame_id.as_str()))
        .collect();
    assert_eq!(
        frames,
        [
            ("base_link", "laser_front"),
            ("base_link", "laser_rear"),
            ("map", "odom")
        ]
    );
    assert!(tf
        .transforms
        .iter()
        .all(|t| t.header.stamp == Time::default()));
    let SimOutput::Map(map) = &out[1] else {
        panic!("second output {:?}", out[1]);
    };
    assert_eq!(map.header.frame_id, "map");
    assert_eq!(map.header.stamp, Time::default());
    assert_eq!(map.info.resolution, 0.05);
    assert_eq!(map.data.len(), (map.info.width * map.info.height) as usize);

    let again = n.handle(advance(0.5));
    assert!(!again
        .iter()
        .any(|o| matches!(o, SimOutput::TfStatic(_) | SimOutput::Map(_))));

    // An explicit start gives the same outputs, and the first handle call does not repeat them.
    let mut m = node();
    let started = m.start();
    assert_eq!(started[..2], out[..2]);
    assert!(m.start().is_empty());
    assert!(!matches!(m.handle(advance(0.0))[0], SimOutput::TfStatic(_)));
}

#[test]
fn same_seed_same_outputs_other_seed_other_outputs() {
    let params = SimParams {
        heading_noise_sigma: 0.1,
        ..SimParams::default()
    };
    let run = |seed: u64| {
        let mut n = SimNode::with_seed(&scenario(30.0), params.clone(), seed).expect("valid");
        let mut outs = n.start();
        for k in 0..20 {
            outs.extend(n.handle(SimInput::CmdVel(cmd(0.4, 0.2))));
            outs.extend(n.handle(advance((k + 1) as f64 * 0.1)));
        }
        outs.extend(n.handle(SimInput::Shutdown));
        outs
    };
    let a = run(9);
    assert!(a.len() > 200, "{}", a.len());
    assert_eq!(a, run(9));
    assert_ne!(a, run(10));
}

#[test]
fn messages_are_stamped_with_sim_time_in_their_frames() {
    let mut n = node();
    n.start();
    let out = n.handle(advance(1.0));
    let mut odom = 0;
    for o in &out {
        match o {
            SimOutput::Odom(m) => {
                assert_eq!(m.header.stamp, Time::from_seconds(odom as f64 / 50.0));
                assert_eq!(
                    (m.header.frame_id.as_str(), m.child_frame_id.as_str()),
                    ("odom", "base_link")
                );
                odom += 1;
            }
            SimOutput::Tf(tf) => {
                let t = &tf.transforms[0];
                assert_eq!(tf.transforms.len(), 1);
                assert_eq!(t.header.stamp, Time::from_seconds((odom - 1) as f64 / 50.0));
                assert_eq!(
                    (t.header.frame_id.as_str(), t.child_frame_id.as_str()),
                    ("odom", "base_link")
                );
            }
            SimOutput::Scan { topic, msg } => {
                let frame = if *topic == SCAN_FRONT {
                    "laser_front"
                } else {
                    "laser_rear"
                };
                assert_eq!(msg.header.frame_id, frame);
                let k = (msg.header.stamp.as_seconds() * 15.0).round();
                assert_eq!(msg.header.stamp, Time::from_seconds(k / 15.0));
            }
            SimOutput::Cloud(c) => assert_eq!(c.header.frame_id, "base_link"),
            SimOutput::Pedestrians(p) => {
                assert_eq!(p.header.frame_id, "map");
                assert_eq!(p.obstacles.len(), 1);
                let k = (p.header.stamp.as_seconds() * 10.0).round();
                assert_eq!(p.header.stamp, Time::from_seconds(k / 10.0));
            }
            _ => {}
        }
    }
    assert_eq!(odom, 51); // 0, 0.02, …, 1.0
                          // One /clock per advance, last, at the new simulated time.
    assert_eq!(
        out.last(),
        Some(&SimOutput::Clock(folla_msgs::rosgraph_msgs::Clock {
            clock: Time::from_seconds(1.0)
        }))
    );
    let clocks = out
        .iter()
        .filter(|o| matches!(o, SimOutput::Clock(_)))
        .count();
    assert_eq!(clocks, 1);
}

#[test]
fn the_rear_scan_comes_before_the_front_one_then_the_cloud() {
    let mut n = node();
    n.start();
    let out = n.handle(advance(1.0));
    // (topic or "cloud", stamp) of every scan and cloud, in order.
    let seq: Vec<(&str, Time, u32)> = out
        .iter()
        .filter_map(|o| match o {
            SimOutput::Scan { topic, msg } => Some((
                *topic,
                msg.header.stamp,
                msg.ranges.iter().filter(|r| r.is_finite()).count() as u32,
            )),
            SimOutput::Cloud(c) => Some(("cloud", c.header.stamp, c.width)),
            _ => None,
        })
        .collect();
    assert_eq!(seq.len(), 3 * 16); // 0, 1/15, …, 15/15
    for triple in seq.chunks(3) {
        let topics: Vec<&str> = triple.iter().map(|s| s.0).collect();
        assert_eq!(topics, [SCAN_REAR, SCAN_FRONT, "cloud"]);
        assert!(triple.iter().all(|s| s.1 == triple[0].1), "{triple:?}");
        // The cloud holds the finite returns of both scans.
        assert_eq!(triple[2].2, triple[0].2 + triple[1].2);
    }
}

#[test]
fn a_nan_command_is_ignored_with_one_warning_per_burst() {
    let mut n = node();
    n.start();
    assert!(warnings(&n.handle(SimInput::CmdVel(cmd(0.3, 0.0)))).is_empty());
    let mut burst = Vec::new();
    for _ in 0..20 {
        burst.extend(n.handle(SimInput::CmdVel(cmd(f64::NAN, 0.0))));
    }
    let w = warnings(&burst);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("non-finite"), "{w:?}");
    // The previous command stays in force: 0.3 m/s for 0.2 s.
    n.handle(advance(0.2));
    let x = n.simulation().wheelchair().pose().x;
    assert!((x - 1.06).abs() < 1e-9, "{x}");
    // A period of simulated time later the next one is let through, with the count.
    n.handle(advance(2.5));
    let w = warnings(&n.handle(SimInput::CmdVel(cmd(0.0, f64::INFINITY))));
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("19 more"), "{w:?}");
}

#[test]
fn a_stamped_command_drives_like_a_plain_one() {
    let run = |input: SimInput| {
        let mut n = node();
        let mut out = n.start();
        out.extend(n.handle(input));
        out.extend(n.handle(advance(0.4)));
        (out, n.simulation().wheelchair().pose().x)
    };
    let twist = cmd(0.5, 0.1);
    let (plain, x_plain) = run(SimInput::CmdVel(twist));
    let stamped = SimInput::CmdVelStamped(TwistStamped {
        header: Header::new(Time::from_seconds(123.0), "base_link"),
        twist,
    });
    let (stamped, x_stamped) = run(stamped);
    assert_eq!(plain, stamped);
    assert_eq!(x_plain, x_stamped);
    assert!(x_plain > 1.15, "{x_plain}");
}

#[test]
fn the_end_is_emitted_once_and_nothing_follows() {
    let mut n = SimNode::new(&scenario(1.0), SimParams::default()).expect("valid");
    n.start();
    let mut ends = Vec::new();
    let mut t = 0.0;
    while t < 3.0 {
        t += 0.25;
        let out = n.handle(advance(t));
        if let Some(i) = out
            .iter()
            .position(|o| matches!(o, SimOutput::Ended { .. }))
        {
            assert_eq!(i, out.len() - 1, "Ended is the last output: {out:?}");
            assert!(matches!(
                out[i - 1],
                SimOutput::Log(_) | SimOutput::Clock(_)
            ));
            ends.push((t, out[i].clone()));
        } else if !ends.is_empty() {
            assert!(out.is_empty(), "after the end: {out:?}");
        }
    }
    assert_eq!(
        ends,
        [(
            1.0,
            SimOutput::Ended {
                reason: EndReason::DurationElapsed
            }
        )]
    );
    assert!(n.ended());
    assert!(n.handle(SimInput::CmdVel(cmd(f64::NAN, 0.0))).is_empty());
    assert!(n.handle(advance(10.0)).is_empty());
    let fin = n.handle(SimInput::Shutdown);
    assert!(!fin.iter().any(is_message), "{fin:?}");
    let reports: Vec<_> = fin
        .iter()
        .filter_map(|o| match o {
            SimOutput::Report(r) => Some(r),
            _ => None,
        })
        .collect();
    assert_eq!(reports.len(), 1);
    assert!((reports[0].sim_time_s - 1.0).abs() < 1e-9);
    assert!(n.handle(SimInput::Shutdown).is_empty());
}

#[test]
fn shutdown_before_the_end_stops_the_run_at_the_simulated_time() {
    let mut n = node();
    n.start();
    n.handle(advance(2.0));
    let fin = n.handle(SimInput::Shutdown);
    let Some(SimOutput::Report(r)) = fin.last() else {
        panic!("{fin:?}");
    };
    assert!(!r.reached_goal);
    assert!((r.sim_time_s - 2.0).abs() < 1e-9, "{}", r.sim_time_s);
    assert!(n.ended());
    assert!(n.handle(advance(3.0)).is_empty());
}
