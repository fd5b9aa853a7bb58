//! The perception node's core, sans IO: messages in at node times, `/obstacles`, `~/markers`
//! and log lines out. A small world (the two lidars on a parked wheelchair, a walking
//! pedestrian, the whole tf tree map → odom → base_link → lasers) feeds it what the node
//! would receive.

mod common;

use common::{cast_ranges, mounts, scan_msg, scan_points, Ped, SCAN_RATE};
use folla_msgs::folla_msgs::ObstacleArray;
use folla_msgs::nav_msgs::OccupancyGrid;
use folla_msgs::point_cloud::xyzi_cloud;
use folla_msgs::sensor_msgs::{LaserScan, PointCloud2};
use folla_msgs::std_msgs::Header;
use folla_msgs::{quaternion, Time};
use folla_perception::node::inputs;
use folla_perception::PerceptionParams;
use folla_perception::{PerceptionInput as I, PerceptionNode, PerceptionOutput as O};
use folla_ros::convert::{occupancy, tf::tf_message};
use folla_ros::core::{Level, LogEvent};
use folla_ros::input_record::{Payload, RecordError, RecordedInput};
use folla_types::{GridMap, Pose2, Vec2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const FRONT: &str = "/scan_front";
const REAR: &str = "/scan_rear";
const CLOUD: &str = "/cloud";
/// The walker's estimate within this of the truth, m.
const POSITION_TOLERANCE: f64 = 0.10;

struct World {
    map_t_odom: Pose2,
    odom_t_base: Pose2,
    /// The walker, at `walker.start` at time `t0`.
    walker: Ped,
    t0: f64,
    /// A person standing behind the wheelchair, seen by the rear lidar.
    standing: Vec2,
    rng: ChaCha8Rng,
}

impl World {
    fn new() -> Self {
        Self {
            map_t_odom: Pose2::new(0.5, -0.3, 0.1),
            odom_t_base: Pose2::new(1.5, 5.4, 0.2),
            walker: Ped::new(3.8, 7.3, 0.3, 0.05),
            t0: 100.0,
            standing: Vec2::new(0.2, 3.5),
            rng: ChaCha8Rng::seed_from_u64(7),
        }
    }

    fn walker_at(&self, t: f64) -> Vec2 {
        self.walker.at(t - self.t0)
    }

    fn base(&self) -> Pose2 {
        self.map_t_odom.compose(&self.odom_t_base)
    }

    fn statics(&self) -> I {
        let [front, rear] = mounts();
        I::TfStatic(tf_message(
            Time::default(),
            [
                ("map", "odom", &self.map_t_odom),
                ("base_link", "laser_front", &front),
                ("base_link", "laser_rear", &rear),
            ],
        ))
    }

    fn tf(&self, t: f64) -> I {
        I::Tf(tf_message(
            Time::from_seconds(t),
            [("odom", "base_link", &self.odom_t_base)],
        ))
    }

    /// The ranges lidar `k` (0 front, 1 rear) sees at `t`.
    fn ranges(&mut self, k: usize, t: f64) -> Vec<f32> {
        let sensor = self.base().compose(&mounts()[k]);
        let people = [(self.walker_at(t), 0.3), (self.standing, 0.3)];
        cast_ranges(&sensor, &people, &[], 0.01, &mut self.rng)
    }

    fn front(&mut self, t: f64) -> I {
        let ranges = self.ranges(0, t);
        scan(
            FRONT,
            scan_msg(Time::from_seconds(t), "laser_front", ranges),
        )
    }

    fn rear(&mut self, t: f64) -> I {
        let ranges = self.ranges(1, t);
        scan(REAR, scan_msg(Time::from_seconds(t), "laser_rear", ranges))
    }

    /// The rear lidar's view as a PointCloud2 in `laser_rear`.
    fn cloud(&mut self, t: f64) -> PointCloud2 {
        let ranges = self.ranges(1, t);
        let header = Header::new(Time::from_seconds(t), "laser_rear");
        xyzi_cloud(header, &scan_points(&ranges))
    }
}

fn scan(topic: &str, msg: LaserScan) -> I {
    I::Scan {
        topic: topic.into(),
        msg,
    }
}

fn at(t: f64) -> Option<Time> {
    Some(Time::from_seconds(t))
}

/// Feeds `inputs` at node time `t`, returning every output.
fn feed(node: &mut PerceptionNode, t: f64, inputs: Vec<I>) -> Vec<O> {
    inputs
        .into_iter()
        .flat_map(|i| node.handle(at(t), i))
        .collect()
}

fn obstacles(out: &[O]) -> Vec<&ObstacleArray> {
    out.iter()
        .filter_map(|o| match o {
            O::Obstacles(m) => Some(m),
            _ => None,
        })
        .collect()
}

fn logs(out: &[O], level: Level) -> Vec<&LogEvent> {
    out.iter()
        .filter_map(|o| match o {
            O::Log(e) if e.level == level => Some(e),
            _ => None,
        })
        .collect()
}

/// Warnings containing `text`.
fn warnings_with<'a>(out: &'a [O], text: &str) -> Vec<&'a str> {
    logs(out, Level::Warn)
        .into_iter()
        .map(|e| e.message.as_str())
        .filter(|m| m.contains(text))
        .collect()
}

/// The obstacle nearest `p`, and its distance.
fn nearest(msg: &ObstacleArray, p: Vec2) -> Option<(u32, f64)> {
    msg.obstacles
        .iter()
        .map(|o| (o.id, (Vec2::new(o.position.x, o.position.y) - p).norm()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// A node with the world's static tf, and scan `k` of the run at `t0 + k / 15`.
fn stamp(t0: f64, k: usize) -> f64 {
    t0 + k as f64 / SCAN_RATE
}

fn node_with(params: PerceptionParams, world: &World) -> PerceptionNode {
    let mut node = PerceptionNode::new(params).unwrap();
    assert!(node.handle(at(100.0), world.statics()).is_empty());
    node
}

/// `n` scan periods from `t0`: /tf, then the rear scan, then the front one (the front, first of
/// `scan_topics`, closes each cycle), plus `extra` inputs per period; all outputs.
fn run(
    node: &mut PerceptionNode,
    world: &mut World,
    t0: f64,
    n: usize,
    mut extra: impl FnMut(&mut World, f64) -> Vec<I>,
) -> Vec<O> {
    let mut out = Vec::new();
    for k in 0..n {
        let t = stamp(t0, k);
        let mut inputs = vec![world.tf(t), world.rear(t)];
        inputs.extend(extra(world, t));
        inputs.push(world.front(t));
        out.extend(feed(node, t, inputs));
    }
    out
}

fn no_extra(_: &mut World, _: f64) -> Vec<I> {
    Vec::new()
}

/// The walker and the standing person are in the last `/obstacles` of `out`, where they are
/// at its stamp; their ids.
fn assert_both_tracked(out: &[O], world: &World) -> (u32, u32) {
    let last = *obstacles(out).last().expect("no /obstacles at all");
    let t = last.header.stamp.as_seconds();
    assert_eq!(last.header.frame_id, "map");
    let (walker, e) = nearest(last, world.walker_at(t)).expect("no obstacle");
    assert!(e < POSITION_TOLERANCE, "walker {e} m off: {last:?}");
    let (standing, e) = nearest(last, world.standing).expect("no obstacle");
    assert!(
        e < POSITION_TOLERANCE,
        "standing person {e} m off: {last:?}"
    );
    assert_eq!(last.obstacles.len(), 2, "a ghost: {last:?}");
    (walker, standing)
}

#[test]
fn each_front_scan_closes_a_cycle_of_both_lidars_and_both_people_are_tracked() {
    let mut world = World::new();
    let mut node = node_with(PerceptionParams::default(), &world);
    let out = run(&mut node, &mut world, 100.0, 30, no_extra);
    let obs = obstacles(&out);
    // Until the first scan topic has spoken, every sweep closes a cycle: the very first rear
    // scan's. Then one cycle per front scan, stamped with it; each followed by its markers.
    assert_eq!(obs.len(), 31);
    assert_eq!(obs[0].header.stamp, Time::from_seconds(100.0));
    for (k, m) in obs[1..].iter().enumerate() {
        assert_eq!(m.header.stamp, Time::from_seconds(stamp(100.0, k)));
    }
    let kinds: Vec<&str> = out
        .iter()
        .map(|o| match o {
            O::Obstacles(_) => "obstacles",
            O::Markers(_) => "markers",
            O::Log(_) => "log",
        })
        .collect();
    assert_eq!(kinds, ["obstacles", "markers"].repeat(31), "{out:?}");
    // The rear lidar alone sees the standing person: both sweeps made each cycle.
    assert_both_tracked(&out, &world);
    let vel = obs[29]
        .obstacles
        .iter()
        .map(|o| o.velocity.x)
        .fold(0.0, f64::max);
    assert!((vel - 0.3).abs() < 0.1, "walker speed {vel}");
    assert!(node.perception().stats().input_points > 0);
}

#[test]
fn without_the_first_scan_topic_for_primary_scan_timeout_every_sweep_closes_a_cycle() {
    let mut world = World::new();
    let params = PerceptionParams {
        primary_scan_timeout: 0.25,
        ..PerceptionParams::default()
    };
    let mut node = node_with(params, &world);
    // A front scan at 100 s closes the first cycle.
    let mut inputs = vec![world.tf(100.0), world.front(100.0)];
    assert_eq!(obstacles(&feed(&mut node, 100.0, inputs)).len(), 1);
    // Then only rear scans: held while the front has been silent ≤ 0.25 s (3 scans) ...
    let mut cycles = Vec::new();
    for k in 1..10 {
        let t = stamp(100.0, k);
        inputs = vec![world.tf(t), world.rear(t)];
        cycles.push(obstacles(&feed(&mut node, t, inputs)).len());
    }
    // ... then each closes a cycle (the first one with the three held sweeps).
    assert_eq!(cycles, [0, 0, 0, 1, 1, 1, 1, 1, 1]);
    // The front is back: the rear waits for it again.
    let t = stamp(100.0, 10);
    inputs = vec![world.tf(t), world.front(t)];
    assert_eq!(obstacles(&feed(&mut node, t, inputs)).len(), 1);
    let t = stamp(100.0, 11);
    inputs = vec![world.tf(t), world.rear(t)];
    assert!(obstacles(&feed(&mut node, t, inputs)).is_empty());

    // The default timeout is 0.2 s: rear scans 0.077, 0.143 s after the front are held, the
    // one 0.21 s after closes a cycle.
    let mut world = World::new();
    let mut node = node_with(PerceptionParams::default(), &world);
    inputs = vec![world.tf(100.0), world.front(100.0)];
    feed(&mut node, 100.0, inputs);
    let mut cycles = Vec::new();
    for k in 1..6 {
        let t = stamp(100.0, k) + 0.01;
        inputs = vec![world.tf(t), world.rear(t)];
        cycles.push(obstacles(&feed(&mut node, t, inputs)).len());
    }
    assert_eq!(cycles, [0, 0, 1, 1, 1]);
}

#[test]
fn nan_and_negative_ranges_warn_once_per_period_with_their_counts_and_the_valid_rays_are_used() {
    let mut world = World::new();
    let mut node = node_with(PerceptionParams::default(), &world);
    let mut spoiled = Vec::new();
    let mut out = Vec::new();
    // 4 s at 15 Hz, every front scan with NaN and negative ranges (on the walker too).
    for k in 0..60 {
        let t = stamp(100.0, k);
        let I::Scan { msg: mut front, .. } = world.front(t) else {
            unreachable!()
        };
        for (i, r) in front.ranges.iter_mut().enumerate() {
            match i % 7 {
                0 => *r = f32::NAN,
                3 => *r = -1.0,
                5 => *r = f32::INFINITY,
                _ => {}
            }
        }
        let nan = front.ranges.iter().filter(|r| r.is_nan()).count();
        let negative = front.ranges.iter().filter(|r| **r < 0.0).count();
        spoiled.push((nan, negative));
        let inputs = vec![world.tf(t), world.rear(t), scan(FRONT, front)];
        out.extend(feed(&mut node, t, inputs));
    }
    let w = warnings_with(&out, "/scan_front: invalid ranges skipped");
    // Beams 0, 7, … are NaN and 3, 10, … negative: 116 of each.
    assert_eq!(spoiled[0], (116, 116));
    assert_eq!(
        w,
        ["/scan_front: invalid ranges skipped (116 NaN, 116 negative of 811), the valid ones used"]
    );
    assert_eq!(logs(&out, Level::Warn).len(), 1, "{out:?}");
    assert_eq!(
        obstacles(&out).len(),
        61,
        "every cycle ran (and the first rear scan's)"
    );
    let ids = assert_both_tracked(&out, &world);

    // 5 s after the first warning, the next one says how many were held back.
    let mut later = Vec::new();
    for k in 60..80 {
        let t = stamp(100.0, k);
        let I::Scan { msg: mut front, .. } = world.front(t) else {
            unreachable!()
        };
        front.ranges[0] = f32::NAN;
        let inputs = vec![world.tf(t), world.rear(t), scan(FRONT, front)];
        later.extend(feed(&mut node, t, inputs));
    }
    let w = warnings_with(
        &later,
        "/scan_front: invalid ranges skipped (1 NaN, 0 negative of 811)",
    );
    assert_eq!(w.len(), 1, "{later:?}");
    assert!(
        w[0].ends_with("(74 more like it since the last report)"),
        "{}",
        w[0]
    );
    assert_eq!(assert_both_tracked(&later, &world), ids);
}

/// Runs 2 s of good scans, then 2 s with `bad` added to every period: the warnings of the bad
/// phase, and whether both people stayed tracked with the same ids.
fn bad_phase(bad: impl FnMut(&mut World, f64) -> Vec<I>) -> Vec<O> {
    let mut world = World::new();
    let mut node = node_with(PerceptionParams::default(), &world);
    let good = run(&mut node, &mut world, 100.0, 30, no_extra);
    let ids = assert_both_tracked(&good, &world);
    let out = run(&mut node, &mut world, stamp(100.0, 30), 30, bad);
    assert_eq!(obstacles(&out).len(), 30, "a cycle per front scan");
    assert_eq!(assert_both_tracked(&out, &world), ids, "tracks kept");
    out
}

/// The bad phase warned exactly once, with `text`.
fn assert_warned_once(out: &[O], text: &str) {
    let all = logs(out, Level::Warn);
    assert_eq!(all.len(), 1, "one warning expected: {all:#?}");
    assert!(
        all[0].message.contains(text),
        "{:?} lacks {text:?}",
        all[0].message
    );
}

#[test]
fn a_range_count_that_does_not_match_the_angles_is_dropped() {
    let out = bad_phase(|w, t| {
        let mut ranges = w.ranges(1, t);
        ranges.truncate(700);
        vec![scan(
            REAR,
            scan_msg(Time::from_seconds(t), "laser_rear", ranges),
        )]
    });
    assert_warned_once(
        &out,
        "/scan_rear: scan dropped: scan has 700 ranges but its angles call for 811",
    );
}

#[test]
fn a_scan_in_a_frame_tf_does_not_know_is_dropped() {
    let out = bad_phase(|w, t| {
        let ranges = w.ranges(1, t);
        vec![scan(
            REAR,
            scan_msg(Time::from_seconds(t), "laser_ghost", ranges),
        )]
    });
    assert_warned_once(
        &out,
        "/scan_rear: dropped, no transform map ← \"laser_ghost\" at 102.000 s",
    );
}

#[test]
fn a_stale_scan_is_dropped_without_touching_the_tracks() {
    let out = bad_phase(|w, t| {
        let ranges = w.ranges(1, t - 30.0);
        vec![scan(
            REAR,
            scan_msg(Time::from_seconds(t - 30.0), "laser_rear", ranges),
        )]
    });
    assert_warned_once(
        &out,
        "/scan_rear: stale input dropped: stamp 72.000 s is 30.000 s old (max_input_age 1 s)",
    );
}

#[test]
fn a_scan_from_the_future_is_dropped_without_holding_back_later_scans() {
    let out = bad_phase(|w, t| {
        let ranges = w.ranges(1, t);
        vec![scan(
            REAR,
            scan_msg(Time::from_seconds(t + 2.0), "laser_rear", ranges),
        )]
    });
    assert_warned_once(
        &out,
        "/scan_rear: input from the future dropped: stamp 104.000 s is 2.000 s ahead of the clock (max_input_lead 0.5 s)",
    );
}

#[test]
fn a_scan_of_a_topic_not_subscribed_is_dropped() {
    let out = bad_phase(|w, t| {
        let ranges = w.ranges(1, t);
        vec![scan(
            "/scan_top",
            scan_msg(Time::from_seconds(t), "laser_rear", ranges),
        )]
    });
    assert_warned_once(&out, "/scan_top: not one of scan_topics, scan dropped");
}

#[test]
fn bad_transforms_are_refused_and_the_good_ones_kept() {
    let out = bad_phase(|_, t| {
        let I::Tf(mut msg) = tf_message_of(t) else {
            unreachable!()
        };
        msg.transforms[0].transform.translation.x = f64::NAN;
        vec![I::Tf(msg)]
    });
    assert_warned_once(&out, "/tf: invalid transform `odom` -> `ghost`");
}

fn tf_message_of(t: f64) -> I {
    I::Tf(tf_message(
        Time::from_seconds(t),
        [("odom", "ghost", &Pose2::default())],
    ))
}

fn cloud_params() -> PerceptionParams {
    PerceptionParams {
        cloud_topics: vec![CLOUD.into()],
        ..PerceptionParams::default()
    }
}

#[test]
fn clouds_are_used_and_bad_ones_dropped_each_with_its_own_warning() {
    // The rear lidar's view comes as a cloud only: the standing person is tracked from it.
    let mut world = World::new();
    let mut node = node_with(cloud_params(), &world);
    let mut out = Vec::new();
    for k in 0..30 {
        let t = stamp(100.0, k);
        let cloud = world.cloud(t);
        let inputs = vec![
            world.tf(t),
            I::Cloud {
                topic: CLOUD.into(),
                msg: cloud,
            },
            world.front(t),
        ];
        out.extend(feed(&mut node, t, inputs));
    }
    assert!(logs(&out, Level::Warn).is_empty(), "{out:?}");
    let ids = assert_both_tracked(&out, &world);

    // Then clouds without x, and clouds cut short, alongside the good ones.
    let mut out = Vec::new();
    for k in 30..60 {
        let t = stamp(100.0, k);
        let good = world.cloud(t);
        let mut no_x = good.clone();
        no_x.fields.remove(0);
        let mut short = good.clone();
        short.data.truncate(short.data.len() - 10);
        let cloud = |msg| I::Cloud {
            topic: CLOUD.into(),
            msg,
        };
        let inputs = vec![
            world.tf(t),
            cloud(no_x),
            cloud(short),
            cloud(good),
            world.front(t),
        ];
        out.extend(feed(&mut node, t, inputs));
    }
    assert_eq!(
        warnings_with(
            &out,
            "/cloud: cloud dropped: point cloud has no field \"x\""
        )
        .len(),
        1,
        "{out:?}"
    );
    assert_eq!(
        warnings_with(&out, "/cloud: cloud dropped: point cloud data has").len(),
        1
    );
    assert_eq!(logs(&out, Level::Warn).len(), 2);
    assert_eq!(assert_both_tracked(&out, &world), ids);
}

fn grid(frame: &str, yaw: f64) -> I {
    let g = GridMap::new(0.05, 200, 200, Vec2::zeros(), vec![0; 40_000]).unwrap();
    let mut msg: OccupancyGrid = occupancy::occupancy_grid(Time::from_seconds(100.0), frame, &g);
    msg.info.origin.orientation = quaternion::from_yaw(yaw);
    I::Map(msg)
}

#[test]
fn a_map_is_used_and_a_bad_one_refused() {
    let mut node = PerceptionNode::new(PerceptionParams::default()).unwrap();
    let out = node.handle(at(1.0), grid("map", 0.0));
    assert_eq!(
        logs(&out, Level::Info)[0].message,
        "map received: 200 × 200 cells of 0.050 m"
    );
    assert!(node.perception().has_map());
    let out = node.handle(at(1.1), grid("odom", 0.0));
    assert_eq!(
        warnings_with(&out, "/map dropped: frame `odom`, expected `map`").len(),
        1
    );
    // Throttled on one key: a rotated map 0.1 s later is not reported again ...
    assert!(node.handle(at(1.2), grid("map", 0.3)).is_empty());
    // ... but after the period it is.
    let out = node.handle(at(6.2), grid("map", 0.3));
    assert_eq!(
        warnings_with(&out, "/map dropped: map origin is rotated").len(),
        1,
        "{out:?}"
    );
}

#[test]
fn a_cycle_before_the_previous_is_dropped_but_a_clock_restart_starts_over() {
    let mut world = World::new();
    let mut node = node_with(PerceptionParams::default(), &world);
    let out = run(&mut node, &mut world, 100.0, 30, no_extra);
    let (walker, _) = assert_both_tracked(&out, &world);

    // A front scan older than the last cycle (reordered delivery): dropped, tracks kept.
    let now = stamp(100.0, 30);
    let late = world.front(stamp(100.0, 28) + 0.01);
    let out = feed(&mut node, now, vec![late]);
    assert!(obstacles(&out).is_empty());
    assert_eq!(
        warnings_with(&out, "inputs out of order: cycle at 101.877 s is before the previous one at 101.933 s, dropped")
            .len(),
        1,
        "{out:?}"
    );
    let out = run(&mut node, &mut world, now, 10, no_extra);
    assert_eq!(assert_both_tracked(&out, &world).0, walker);

    // The simulator restarts: the node clock goes back to 0.5 s, /tf starts over. Tracks and
    // tf history reset: the walker is found again (from the new odom → base_link samples), with
    // a new id.
    world.walker = Ped::new(2.5, 7.5, 0.3, 0.05);
    world.t0 = 0.5;
    let out = run(&mut node, &mut world, 0.5, 30, no_extra);
    let w = logs(&out, Level::Warn);
    assert_eq!(w.len(), 1, "{w:#?}");
    assert!(
        w[0].message
            .starts_with("the clock went back from 102.600 s to 0.500 s: tracks"),
        "{}",
        w[0].message
    );
    let (again, _) = assert_both_tracked(&out, &world);
    assert!(
        again > walker,
        "ids are never reused: {again} after {walker}"
    );
}

#[test]
fn without_a_clock_time_stamps_are_not_judged() {
    let mut world = World::new();
    world.t0 = 5.0;
    let mut node = node_with(PerceptionParams::default(), &world);
    let mut out = Vec::new();
    for k in 0..10 {
        // Stamps far in the past: no clock to compare them with.
        let t = stamp(5.0, k);
        for i in [world.tf(t), world.rear(t), world.front(t)] {
            out.extend(node.handle(None, i));
        }
    }
    assert!(logs(&out, Level::Warn).is_empty(), "{out:?}");
    assert_eq!(
        obstacles(&out).len(),
        1 + 10,
        "the first rear scan's cycle, then the fronts'"
    );
    assert_both_tracked(&out, &world);
}

#[test]
fn the_same_inputs_give_the_same_outputs() {
    let outputs = || {
        let mut world = World::new();
        let mut node = node_with(cloud_params(), &world);
        let mut out = run(&mut node, &mut world, 100.0, 20, |w, t| {
            let cloud = w.cloud(t);
            vec![I::Cloud {
                topic: CLOUD.into(),
                msg: cloud,
            }]
        });
        // A fault or two, so the log lines are compared too.
        let mut short = world.cloud(102.0);
        short.data.pop();
        out.extend(node.handle(
            at(102.0),
            I::Cloud {
                topic: CLOUD.into(),
                msg: short,
            },
        ));
        out
    };
    let (a, b) = (outputs(), outputs());
    // The first rear scan and the first cloud close cycles of their own (no front scan yet).
    assert_eq!(obstacles(&a).len(), 2 + 20);
    assert_eq!(logs(&a, Level::Warn).len(), 1);
    assert!(a == b, "two runs of the same inputs differ");
}

#[test]
fn the_shutdown_summary_counts_cycles_and_drops() {
    let mut world = World::new();
    let mut node = node_with(PerceptionParams::default(), &world);
    run(&mut node, &mut world, 100.0, 12, no_extra);
    let stale = world.rear(90.0);
    feed(&mut node, 101.0, vec![stale]);
    let out = node.handle(at(101.0), I::Shutdown);
    let [O::Log(e)] = out.as_slice() else {
        panic!("{out:?}")
    };
    assert_eq!(e.level, Level::Info);
    assert!(
        e.message
            .starts_with("perception stopped: 13 cycles, cycle CPU ms p50 "),
        "{}",
        e.message
    );
    assert!(
        e.message.ends_with(", 24 scans and clouds used, 1 dropped"),
        "{}",
        e.message
    );
}

#[test]
fn every_input_round_trips_through_its_record() {
    let mut world = World::new();
    let mut cloud = world.cloud(1.5);
    cloud.data[3] = 0xff;
    let all = [
        world.front(1.25),
        world.rear(1.5),
        I::Cloud {
            topic: CLOUD.into(),
            msg: cloud,
        },
        grid("map", 0.0),
        world.tf(1.0 / 3.0),
        world.statics(),
        I::Shutdown,
    ];
    for input in all {
        let p = input.payload().unwrap();
        assert_eq!(I::from_payload(&p).unwrap(), input);
    }
    // The record names: scans and clouds under their topic, the rest fixed.
    assert_eq!(world.front(1.0).payload().unwrap().input, FRONT);
    assert_eq!(world.tf(1.0).payload().unwrap().input, inputs::TF);
    assert_eq!(world.statics().payload().unwrap().input, inputs::TF_STATIC);
    assert_eq!(grid("map", 0.0).payload().unwrap().input, inputs::MAP);
    let unknown = Payload::bare("/odom");
    assert!(matches!(
        I::from_payload(&unknown),
        Err(RecordError::UnknownInput { .. })
    ));
    let mut garbage = world.front(1.0).payload().unwrap();
    garbage.data.truncate(7);
    assert!(matches!(
        I::from_payload(&garbage),
        Err(RecordError::Decode { .. })
    ));
}
