//! Bit-for-bit guard on the node core's outputs: randomised crowds in randomised rooms (with a
//! map, without one, with the segment filter on the map's path, with bad ranges) through
//! [`PerceptionNode::handle`], every output, track and virtual box of every cycle digested, and
//! compared with the digests recorded in `tests/data/equality_digests.txt`.
//!
//! The recorded digests were made by the straightforward implementation before any speed work;
//! a faster core must give the same bits. Two digests per cycle: the inputs' (scans, tf),
//! so that a change of the lidar simulator or of the platform's `sin`/`cos` is told apart from
//! a change of perception, and the outputs'.
//!
//! To record anew (only when perception's behaviour is meant to change):
//! `FOLLA_RECORD_DIGESTS=1 cargo test -p folla_perception --test equality`.

mod common;

use common::{cast_ranges, mounts, scan_msg, SCAN_RATE};
use folla_msgs::Time;
use folla_perception::{PerceptionInput as I, PerceptionNode, PerceptionParams};
use folla_ros::convert::{occupancy::occupancy_grid, tf::tf_message};
use folla_types::{GridMap, Polygon, Pose2, Vec2, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;
use std::path::PathBuf;

const SCENARIOS: u64 = 24;
const CYCLES: u64 = 36;

/// FNV-1a, 64 bits: stable across Rust versions (unlike `DefaultHasher`).
#[derive(Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= u64::from(x);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    /// `{:?}` prints every f64 as its shortest round-trip form, so equal text is equal bits.
    fn debug(&mut self, v: &impl std::fmt::Debug) {
        self.bytes(format!("{v:?}").as_bytes());
    }
}

/// One randomised scenario: a room, maybe pillars, a crowd walking in straight lines, the
/// wheelchair driving slowly, and which of the node's paths it takes.
struct Scenario {
    world: World,
    peds: Vec<(Vec2, Vec2, f64)>,
    base: Pose2,
    base_velocity: (f64, f64),
    with_map: bool,
    params: PerceptionParams,
    /// Chance of a NaN range, per beam.
    nan_rate: f64,
}

fn scenario(seed: u64) -> Scenario {
    let mut rng = ChaCha8Rng::seed_from_u64(1000 + seed);
    let (w, h) = (rng.gen_range(6.0..18.0), rng.gen_range(6.0..14.0));
    let pillars = (0..rng.gen_range(0..4))
        .map(|_| {
            let (x, y) = (rng.gen_range(1.0..w - 1.5), rng.gen_range(1.0..h - 1.5));
            let s = rng.gen_range(0.2..0.6);
            Polygon::new(vec![
                Vec2::new(x, y),
                Vec2::new(x + s, y),
                Vec2::new(x + s, y + s),
                Vec2::new(x, y + s),
            ])
        })
        .collect();
    let world = World::new([0.0, 0.0, w, h], pillars).unwrap();
    // Up to 45 people, some standing, some in pairs close enough to merge into one cluster.
    let n = rng.gen_range(0..46);
    let mut peds: Vec<(Vec2, Vec2, f64)> = Vec::new();
    for _ in 0..n {
        let p = if !peds.is_empty() && rng.gen_bool(0.2) {
            peds[rng.gen_range(0..peds.len())].0 + Vec2::new(rng.gen_range(-0.7..0.7), 0.65)
        } else {
            Vec2::new(rng.gen_range(0.4..w - 0.4), rng.gen_range(0.4..h - 0.4))
        };
        let v = if rng.gen_bool(0.3) {
            Vec2::zeros()
        } else {
            Vec2::new(rng.gen_range(-1.2..1.2), rng.gen_range(-1.2..1.2))
        };
        peds.push((p, v, rng.gen_range(0.2..0.35)));
    }
    let base = Pose2::new(
        rng.gen_range(1.5..w - 1.5),
        rng.gen_range(1.5..h - 1.5),
        rng.gen_range(-3.1..3.1),
    );
    let mut params = PerceptionParams::default();
    let with_map = !seed.is_multiple_of(3);
    if seed % 4 == 1 {
        params.straight_segment_filter_with_map = true;
    }
    if seed % 5 == 2 {
        params.decimation_distance = 0.0;
    }
    Scenario {
        world,
        peds,
        base,
        base_velocity: (rng.gen_range(-0.5..0.8), rng.gen_range(-0.4..0.4)),
        with_map,
        params,
        nan_rate: if seed % 6 == 5 { 0.01 } else { 0.0 },
    }
}

/// Per cycle: (inputs digest, outputs digest).
fn run(seed: u64) -> Vec<(u64, u64)> {
    let s = scenario(seed);
    let walls = s.world.segments();
    let mut node = PerceptionNode::new(s.params.clone()).unwrap();
    let [front, rear] = mounts();
    let statics = tf_message(
        Time::default(),
        [
            ("map", "odom", &Pose2::default()),
            ("base_link", "laser_front", &front),
            ("base_link", "laser_rear", &rear),
        ],
    );
    let t0 = Time::from_seconds(1.0);
    let mut out = Fnv::new();
    if s.with_map {
        let map = GridMap::from_world(&s.world, 0.05).unwrap();
        out.debug(&node.handle(Some(t0), I::Map(occupancy_grid(t0, "map", &map))));
    }
    out.debug(&node.handle(Some(t0), I::TfStatic(statics)));
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut digests = Vec::new();
    for k in 0..CYCLES {
        let dt = k as f64 / SCAN_RATE;
        let t = Time::from_nanos(1_000_000_000 + (dt * 1e9) as i64);
        let (v, w) = s.base_velocity;
        let base = Pose2::new(
            s.base.x + v * dt * s.base.yaw.cos(),
            s.base.y + v * dt * s.base.yaw.sin(),
            s.base.yaw + w * dt,
        );
        let now: Vec<(Vec2, f64)> = s.peds.iter().map(|(p, v, r)| (p + v * dt, *r)).collect();
        let mut scans = Vec::new();
        for m in [&front, &rear] {
            let mut r = cast_ranges(&base.compose(m), &now, &walls, 0.02, &mut rng);
            for x in &mut r {
                if s.nan_rate > 0.0 && rng.gen_bool(s.nan_rate) {
                    *x = f32::NAN;
                }
            }
            scans.push(r);
        }
        let inputs = [
            I::Tf(tf_message(t, [("odom", "base_link", &base)])),
            I::Scan {
                topic: "/scan_rear".into(),
                msg: scan_msg(t, "laser_rear", scans[1].clone()),
            },
            I::Scan {
                topic: "/scan_front".into(),
                msg: scan_msg(t, "laser_front", scans[0].clone()),
            },
        ];
        let mut input = Fnv::new();
        input.debug(&inputs);
        for i in inputs {
            out.debug(&node.handle(Some(t), i));
        }
        let p = node.perception();
        out.debug(&p.tracks());
        out.debug(&p.virtual_boxes());
        out.debug(p.stats());
        digests.push((input.0, out.0));
    }
    digests
}

fn digests_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/equality_digests.txt")
}

fn render(all: &[(u64, Vec<(u64, u64)>)]) -> String {
    let mut s = String::from("# seed cycle inputs outputs (FNV-1a of the Debug text)\n");
    for (seed, cycles) in all {
        for (k, (i, o)) in cycles.iter().enumerate() {
            let _ = writeln!(s, "{seed} {k} {i:016x} {o:016x}");
        }
    }
    s
}

#[test]
fn outputs_are_bit_for_bit_the_recorded_ones() {
    let all: Vec<(u64, Vec<(u64, u64)>)> = (0..SCENARIOS).map(|s| (s, run(s))).collect();
    let text = render(&all);
    if std::env::var_os("FOLLA_RECORD_DIGESTS").is_some() {
        std::fs::create_dir_all(digests_path().parent().unwrap()).unwrap();
        std::fs::write(digests_path(), &text).unwrap();
        return;
    }
    let recorded = std::fs::read_to_string(digests_path()).expect("recorded digests");
    let want: Vec<&str> = recorded.lines().skip(1).collect();
    let got: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(got.len(), want.len(), "number of cycles");
    for (g, w) in got.iter().zip(&want) {
        let (gf, wf): (Vec<&str>, Vec<&str>) = (g.split(' ').collect(), w.split(' ').collect());
        assert_eq!(
            gf[..3],
            wf[..3],
            "the inputs changed (lidar simulator or platform maths), not perception: \
             these digests cannot judge this build"
        );
        assert_eq!(
            gf[3], wf[3],
            "scenario {} cycle {}: outputs differ from the recorded ones",
            gf[0], gf[1]
        );
    }
}

#[test]
fn the_digest_sees_a_one_ulp_change() {
    // The guard can fail: one bit of one obstacle changes the digest.
    let o = folla_types::Obstacle::new(1, Vec2::new(1.0, 2.0), Vec2::zeros(), 0.3);
    let mut nudged = o;
    nudged.radius = f64::from_bits(o.radius.to_bits() + 1);
    let (mut a, mut b) = (Fnv::new(), Fnv::new());
    a.debug(&o);
    b.debug(&nudged);
    assert_ne!(a.0, b.0);
}
