//! The monitor's core as its binary drives it: messages with the node clock's time in,
//! `/cmd_vel` (and `~/state`) out.

use folla_msgs::cdr;
use folla_msgs::geometry_msgs::{Twist, TwistStamped, Vector3};
use folla_msgs::sensor_msgs::LaserScan;
use folla_msgs::std_msgs::Header;
use folla_msgs::tf2_msgs::TFMessage;
use folla_msgs::Time;
use folla_ros::convert::tf::transform_stamped;
use folla_ros::core::Level;
use folla_safety::ros_convert::{counts_of, state_keys};
use folla_safety::{Command, MonitorInput, MonitorNode, MonitorOutput, MonitorParams};
use folla_types::Pose2;

const FRONT: &str = "/scan_front";
const REAR: &str = "/scan_rear";

fn at(t: f64) -> Option<Time> {
    Some(Time::from_seconds(t))
}

/// A monitor with both lasers' mounts known: front at C facing forward, rear facing back.
fn monitor() -> MonitorNode {
    monitor_with(MonitorParams::default())
}

fn monitor_with(params: MonitorParams) -> MonitorNode {
    monitor_mounted(
        params,
        Pose2::default(),
        Pose2::new(0.0, 0.0, std::f64::consts::PI),
    )
}

/// A monitor with the lidars at `front` and `rear` in base_link.
fn monitor_mounted(params: MonitorParams, front: Pose2, rear: Pose2) -> MonitorNode {
    let mut m = MonitorNode::new(params).unwrap();
    let statics = TFMessage {
        transforms: vec![
            transform_stamped(Time::default(), "base_link", "laser_front", &front),
            transform_stamped(Time::default(), "base_link", "laser_rear", &rear),
        ],
    };
    assert!(m
        .handle(at(0.0), MonitorInput::TfStatic(statics))
        .is_empty());
    m
}

/// A scan of 181 beams over ±90° with every range `range` (∞: nothing seen).
fn scan(frame: &str, t: f64, range: f32) -> LaserScan {
    LaserScan {
        header: Header::new(Time::from_seconds(t), frame),
        angle_min: -std::f32::consts::FRAC_PI_2,
        angle_max: std::f32::consts::FRAC_PI_2,
        angle_increment: std::f32::consts::PI / 180.0,
        range_min: 0.05,
        range_max: 10.0,
        ranges: vec![range; 181],
        ..LaserScan::default()
    }
}

fn scans(m: &mut MonitorNode, t: f64, front: f32) -> Vec<MonitorOutput> {
    let mut out = m.handle(
        at(t),
        MonitorInput::Scan {
            topic: FRONT.into(),
            msg: scan("laser_front", t, front),
        },
    );
    out.extend(m.handle(
        at(t),
        MonitorInput::Scan {
            topic: REAR.into(),
            msg: scan("laser_rear", t, f32::INFINITY),
        },
    ));
    out
}

/// A Twist with every component set, so that a pass-through that rebuilt the message would
/// show.
fn twist(v: f64, w: f64) -> Twist {
    Twist {
        linear: Vector3::new(v, 0.013, -0.002),
        angular: Vector3::new(0.001, -0.004, w),
    }
}

fn cmds(out: &[MonitorOutput]) -> Vec<Command> {
    out.iter()
        .filter_map(|o| match o {
            MonitorOutput::Cmd(c) => Some(c.clone()),
            _ => None,
        })
        .collect()
}

fn plain(c: &Command) -> &Twist {
    match c {
        Command::Plain(t) => t,
        Command::Stamped(s) => &s.twist,
    }
}

fn state_value(out: &[MonitorOutput], key: &str) -> Option<String> {
    out.iter().find_map(|o| match o {
        MonitorOutput::State(d) => d.status[0]
            .values
            .iter()
            .find(|v| v.key == key)
            .map(|v| v.value.clone()),
        _ => None,
    })
}

#[test]
fn below_its_limits_the_command_passes_byte_for_byte() {
    let mut m = monitor();
    scans(&mut m, 1.0, 5.0);
    let sent = twist(0.6, 0.31);
    let out = m.handle(at(1.01), MonitorInput::Cmd(Command::Plain(sent)));
    let c = cmds(&out);
    assert_eq!(c.len(), 1);
    assert_eq!(
        cdr::to_vec(plain(&c[0])).unwrap(),
        cdr::to_vec(&sent).unwrap()
    );
    assert_eq!(
        state_value(&out, state_keys::MODEL).as_deref(),
        Some("none")
    );
    // Stamped commands too, header and all.
    let mut m = monitor_with(MonitorParams {
        stamped_cmd_vel: true,
        ..MonitorParams::default()
    });
    scans(&mut m, 1.0, 5.0);
    let stamped = TwistStamped {
        header: Header::new(Time::new(1, 5), "base_link"),
        twist: sent,
    };
    let out = m.handle(
        at(1.01),
        MonitorInput::Cmd(Command::Stamped(stamped.clone())),
    );
    match &cmds(&out)[0] {
        Command::Stamped(s) => assert_eq!(cdr::to_vec(s).unwrap(), cdr::to_vec(&stamped).unwrap()),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_person_ahead_slows_the_next_command_and_one_too_near_to_wait_for_is_rechecked_at_once() {
    let p = MonitorParams::default();
    let mut m = monitor();
    scans(&mut m, 1.0, 5.0);
    let out = m.handle(at(1.0), MonitorInput::Cmd(Command::Plain(twist(0.6, 0.0))));
    assert_eq!(plain(&cmds(&out)[0]).linear.x, 0.6);
    // Someone 1 m ahead at the next scan: inside the command's reach (0.6 m/s for 1 s, plus the
    // footprint), but a stop at a_brake within the free distance is still possible, so the
    // limit waits for the controller's next command.
    let out = scans(&mut m, 1.067, 1.0);
    assert!(cmds(&out).is_empty(), "{out:?}");
    let out = m.handle(at(1.2), MonitorInput::Cmd(Command::Plain(twist(0.6, 0.0))));
    let v = plain(&cmds(&out)[0]).linear.x;
    assert!(v < 0.6 && v > 0.0, "v {v}");
    // No harder than a_max from the 0.6 m/s sent 0.2 s before.
    assert!(v >= 0.6 - p.a_max * 0.2 - 1e-9, "v {v}");
    assert_eq!(
        state_value(&out, state_keys::MODEL).as_deref(),
        Some("approach")
    );
    let counts = |out: &[MonitorOutput]| {
        out.iter()
            .find_map(|o| match o {
                MonitorOutput::State(d) => counts_of(d),
                _ => None,
            })
            .unwrap()
    };
    assert_eq!((counts(&out).activations, counts(&out).limited), (1, 1));
    // Someone at 0.15 m beyond the footprint at the next scan leaves no time for the
    // controller. The command is sent again at once, as fast as a stop within that distance at
    // a_brake allows.
    let near = p.approach_radius() + 0.15;
    let out = scans(&mut m, 1.267, near as f32);
    let c = cmds(&out);
    assert_eq!(c.len(), 1, "{out:?}");
    let v2 = plain(&c[0]).linear.x;
    let free: f64 = state_value(&out, state_keys::FREE_DISTANCE)
        .unwrap()
        .parse()
        .unwrap();
    assert!((free - 0.15).abs() < 1e-3, "free {free}");
    assert!(
        (v2 - (2.0 * p.a_brake * free).sqrt()).abs() < 1e-3,
        "v {v2}, free {free}"
    );
    assert!(v2 < v, "{v2} after {v}");
    assert_eq!((counts(&out).activations, counts(&out).limited), (1, 2));
    // The same scan again changes nothing: nothing is sent.
    let out = scans(&mut m, 1.267, near as f32);
    assert!(cmds(&out).is_empty(), "{out:?}");
}

#[test]
fn a_covered_lidar_stops_motion_towards_it_but_not_a_turn_or_moving_away() {
    // The chair's mounts: front-left and rear-right corners, outside its circle.
    let mut m = monitor_mounted(
        MonitorParams::default(),
        Pose2::new(0.45, 0.30, 45f64.to_radians()),
        Pose2::new(-0.45, -0.30, (-135f64).to_radians()),
    );
    // Someone stands over the rear lidar: every reading too close to range.
    let covered = |m: &mut MonitorNode, t: f64| {
        let mut out = m.handle(
            at(t),
            MonitorInput::Scan {
                topic: FRONT.into(),
                msg: scan("laser_front", t, f32::INFINITY),
            },
        );
        out.extend(m.handle(
            at(t),
            MonitorInput::Scan {
                topic: REAR.into(),
                msg: scan("laser_rear", t, f32::NEG_INFINITY),
            },
        ));
        out
    };
    let out = covered(&mut m, 1.0);
    let warned = out.iter().any(|o| {
        matches!(o, MonitorOutput::Log(e) if e.level == Level::Warn && e.message.contains("covered"))
    });
    assert!(warned, "{out:?}");
    // Backing towards it: stopped, the turn kept.
    let out = m.handle(at(1.0), MonitorInput::Cmd(Command::Plain(twist(-0.3, 0.2))));
    let c = *plain(&cmds(&out)[0]);
    assert_eq!((c.linear.x, c.angular.z), (0.0, 0.2), "{c:?}");
    assert_eq!(
        state_value(&out, state_keys::MODEL).as_deref(),
        Some("stop")
    );
    // Driving away from it, and turning in place, pass unchanged.
    for cmd in [twist(0.3, 0.0), twist(0.0, 0.5)] {
        covered(&mut m, 1.2);
        let out = m.handle(at(1.2), MonitorInput::Cmd(Command::Plain(cmd)));
        assert_eq!(plain(&cmds(&out)[0]), &cmd);
    }
}

#[test]
fn stale_scans_send_zero_and_the_timer_stops_a_moving_chair() {
    let mut m = monitor();
    // No scan yet: zero.
    let out = m.handle(at(0.5), MonitorInput::Cmd(Command::Plain(twist(0.4, 0.0))));
    assert_eq!(plain(&cmds(&out)[0]).linear.x, 0.0);
    assert_eq!(
        state_value(&out, state_keys::MODEL).as_deref(),
        Some("stale")
    );
    assert!(out
        .iter()
        .any(|o| matches!(o, MonitorOutput::Log(e) if e.level == Level::Warn)));
    scans(&mut m, 1.0, 5.0);
    let out = m.handle(at(1.1), MonitorInput::Cmd(Command::Plain(twist(0.4, 0.0))));
    assert_eq!(plain(&cmds(&out)[0]).linear.x, 0.4);
    // The lidars fall silent; 0.3 s later the timer sends zero once.
    assert!(!m.tick_due(Time::from_seconds(1.25)));
    assert!(m.tick_due(Time::from_seconds(1.35)));
    let out = m.handle(at(1.35), MonitorInput::Tick);
    assert_eq!(plain(&cmds(&out)[0]).linear.x, 0.0);
    assert!(!m.tick_due(Time::from_seconds(1.4)));
    // A command meanwhile is zero too.
    let out = m.handle(at(1.4), MonitorInput::Cmd(Command::Plain(twist(0.4, 0.0))));
    assert_eq!(plain(&cmds(&out)[0]).linear.x, 0.0);
}

#[test]
fn bad_input_is_dropped_with_a_warning_and_the_node_keeps_going() {
    let mut m = monitor();
    let mut bad = scan("laser_front", 1.0, 5.0);
    bad.angle_increment = f32::NAN;
    let out = m.handle(
        at(1.0),
        MonitorInput::Scan {
            topic: FRONT.into(),
            msg: bad,
        },
    );
    assert!(matches!(&out[..], [MonitorOutput::Log(e)] if e.message.contains("scan dropped")));
    let unknown = m.handle(
        at(1.0),
        MonitorInput::Scan {
            topic: FRONT.into(),
            msg: scan("laser_unknown", 1.0, 5.0),
        },
    );
    assert!(matches!(&unknown[..], [MonitorOutput::Log(e)] if e.message.contains("no transform")));
    scans(&mut m, 1.0, 5.0);
    let out = m.handle(
        at(1.0),
        MonitorInput::Cmd(Command::Plain(twist(f64::NAN, 0.0))),
    );
    assert_eq!(plain(&cmds(&out)[0]).linear.x, 0.0);
    let out = m.handle(at(1.02), MonitorInput::Cmd(Command::Plain(twist(0.3, 0.0))));
    assert_eq!(plain(&cmds(&out)[0]).linear.x, 0.3);
}
