//! The tf buffer: per-edge time histories of `/tf` and `/tf_static`, and lookups that chain
//! through the tree with interpolation.
//!
//! Pure logic, no DDS: [`crate::NodeRuntime::tf_listener`] feeds a shared [`TfBuffer`] from
//! the two topics. Semantics follow tf2:
//! - each child frame has one parent; an edge holds the samples of the last
//!   `cache_duration` seconds (static edges hold one, valid at all times);
//! - `lookup(target, source, t)` gives `target_T_source`, the transform that maps
//!   coordinates in `source` into `target` (tf2's `lookupTransform(target, source, t)`);
//! - between two samples the translation is interpolated linearly and the rotation by slerp;
//! - [`LookupTime::Latest`] is tf2's "time 0": the latest time at which every edge of the
//!   chain is known.
//!
//! Deviation from tf2: tf2 never extrapolates; here a request up to `future_tolerance`
//! seconds newer than an edge's newest sample holds that sample (odometry at 50 Hz would
//! otherwise fail every lookup "at now"). Beyond it the error is [`TfError::InFuture`].

use std::collections::{BTreeMap, VecDeque};

use folla_msgs::geometry_msgs::TransformStamped;
use folla_types::Pose2;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use thiserror::Error;

/// A rigid transform (nalgebra).
pub type Transform3 = Isometry3<f64>;

/// When to look a transform up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LookupTime {
    /// The latest time at which the whole chain is known (tf2's time 0).
    Latest,
    /// This time, nanoseconds (same clock as the stamps).
    At(i64),
}

impl LookupTime {
    /// A lookup at `t` seconds.
    pub fn at_secs(t: f64) -> Self {
        LookupTime::At((t * 1e9).round() as i64)
    }
}

/// Why a lookup or an insert failed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TfError {
    /// No transform mentions this frame.
    #[error("frame `{0}` is unknown to the tf buffer")]
    UnknownFrame(String),
    /// Both frames are known but in different trees.
    #[error("no tf path from `{source_frame}` to `{target}`: they are not in the same tree")]
    NoPath {
        /// Target frame.
        target: String,
        /// Source frame.
        source_frame: String,
    },
    /// The requested time is older than the oldest sample kept for an edge.
    #[error("tf `{parent}` -> `{child}`: requested time {requested:.3} s is older than the oldest kept sample {oldest:.3} s")]
    TooOld {
        /// Edge parent.
        parent: String,
        /// Edge child.
        child: String,
        /// Requested, s.
        requested: f64,
        /// Oldest sample, s.
        oldest: f64,
    },
    /// The requested time is newer than an edge's newest sample plus the tolerance.
    #[error("tf `{parent}` -> `{child}`: requested time {requested:.3} s is {ahead:.3} s after the newest sample {newest:.3} s (tolerance {tolerance:.3} s)")]
    InFuture {
        /// Edge parent.
        parent: String,
        /// Edge child.
        child: String,
        /// Requested, s.
        requested: f64,
        /// Newest sample, s.
        newest: f64,
        /// requested − newest, s.
        ahead: f64,
        /// The tolerance, s.
        tolerance: f64,
    },
    /// A transform with NaN/infinite values or a zero quaternion, or a frame its own parent.
    #[error("invalid transform `{parent}` -> `{child}`: {reason}")]
    Invalid {
        /// Edge parent.
        parent: String,
        /// Edge child.
        child: String,
        /// What is wrong.
        reason: String,
    },
}

#[derive(Debug, Clone)]
struct Edge {
    parent: String,
    is_static: bool,
    /// Samples sorted by stamp (ns).
    history: VecDeque<(i64, Transform3)>,
}

/// The buffer. `cache_duration` and `future_tolerance` in seconds.
#[derive(Debug, Clone)]
pub struct TfBuffer {
    edges: BTreeMap<String, Edge>,
    cache_nanos: i64,
    tolerance_nanos: i64,
}

impl Default for TfBuffer {
    /// 10 s of history (tf2's default), 0.1 s future tolerance.
    fn default() -> Self {
        Self::new(10.0, 0.1)
    }
}

fn strip(frame: &str) -> &str {
    frame.trim_start_matches('/')
}

fn secs(n: i64) -> f64 {
    n as f64 * 1e-9
}

/// Linear interpolation of translation, slerp of rotation; `s` in [0, 1].
fn interpolate(a: &Transform3, b: &Transform3, s: f64) -> Transform3 {
    let t = a.translation.vector.lerp(&b.translation.vector, s);
    let r = a
        .rotation
        .try_slerp(&b.rotation, s, 1e-9)
        // Opposite rotations (180° apart): no unique path; keep the nearer endpoint.
        .unwrap_or(if s < 0.5 { a.rotation } else { b.rotation });
    Transform3::from_parts(Translation3::from(t), r)
}

/// A [`Transform3`] from a ROS transform message's parts.
pub fn transform_from_msg(t: &folla_msgs::geometry_msgs::Transform) -> Result<Transform3, String> {
    let v = Vector3::new(t.translation.x, t.translation.y, t.translation.z);
    let q = Quaternion::new(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
    if !v.iter().all(|x| x.is_finite()) || !q.coords.iter().all(|x| x.is_finite()) {
        return Err("non-finite value".into());
    }
    if q.norm() < 1e-6 {
        return Err("zero quaternion".into());
    }
    Ok(Transform3::from_parts(
        Translation3::from(v),
        UnitQuaternion::from_quaternion(q),
    ))
}

/// The planar part of a transform: x, y and yaw about z.
pub fn to_pose2(t: &Transform3) -> Pose2 {
    let (_, _, yaw) = t.rotation.euler_angles();
    Pose2 {
        x: t.translation.x,
        y: t.translation.y,
        yaw,
    }
}

impl TfBuffer {
    /// A buffer keeping `cache_duration` s of history and holding the newest sample for
    /// requests up to `future_tolerance` s ahead of it.
    pub fn new(cache_duration: f64, future_tolerance: f64) -> Self {
        Self {
            edges: BTreeMap::new(),
            cache_nanos: (cache_duration.max(0.0) * 1e9) as i64,
            tolerance_nanos: (future_tolerance.max(0.0) * 1e9) as i64,
        }
    }

    /// Known frames (children and parents), sorted.
    pub fn frames(&self) -> Vec<String> {
        let mut f: Vec<String> = self
            .edges
            .iter()
            .flat_map(|(c, e)| [c.clone(), e.parent.clone()])
            .collect();
        f.sort();
        f.dedup();
        f
    }

    fn knows(&self, frame: &str) -> bool {
        self.edges.contains_key(frame) || self.edges.values().any(|e| e.parent == frame)
    }

    /// Adds `parent_T_child` at `stamp` (ns). A static transform replaces the edge's history.
    /// A frame that changes parent starts a new history.
    pub fn insert(
        &mut self,
        parent: &str,
        child: &str,
        stamp: i64,
        transform: Transform3,
        is_static: bool,
    ) -> Result<(), TfError> {
        let (parent, child) = (strip(parent), strip(child));
        let invalid = |reason: &str| TfError::Invalid {
            parent: parent.to_string(),
            child: child.to_string(),
            reason: reason.to_string(),
        };
        if parent.is_empty() || child.is_empty() {
            return Err(invalid("empty frame id"));
        }
        if parent == child {
            return Err(invalid("a frame cannot be its own parent"));
        }
        // Refuse loops: `child` must not be an ancestor of `parent`.
        let mut cur = parent;
        let mut steps = 0;
        while let Some(e) = self.edges.get(cur) {
            if e.parent == child {
                return Err(invalid("this edge would close a loop in the tree"));
            }
            cur = &e.parent;
            steps += 1;
            if steps > 10_000 {
                break;
            }
        }
        let edge = self.edges.entry(child.to_string()).or_insert_with(|| Edge {
            parent: parent.to_string(),
            is_static,
            history: VecDeque::new(),
        });
        if edge.parent != parent || edge.is_static != is_static || is_static {
            edge.parent = parent.to_string();
            edge.is_static = is_static;
            edge.history.clear();
        }
        let pos = edge.history.partition_point(|(t, _)| *t <= stamp);
        if pos > 0 && edge.history[pos - 1].0 == stamp {
            edge.history[pos - 1].1 = transform;
        } else {
            edge.history.insert(pos, (stamp, transform));
        }
        if let Some(&(newest, _)) = edge.history.back() {
            while edge.history.len() > 1
                && edge
                    .history
                    .front()
                    .is_some_and(|(t, _)| newest - *t > self.cache_nanos)
            {
                edge.history.pop_front();
            }
        }
        Ok(())
    }

    /// Adds every transform of a `TFMessage` (from `/tf` or, with `is_static`, `/tf_static`).
    /// Invalid ones are skipped and returned, valid ones kept.
    pub fn insert_msgs(&mut self, msgs: &[TransformStamped], is_static: bool) -> Vec<TfError> {
        let mut errors = Vec::new();
        for m in msgs {
            let r = transform_from_msg(&m.transform)
                .map_err(|reason| TfError::Invalid {
                    parent: m.header.frame_id.clone(),
                    child: m.child_frame_id.clone(),
                    reason,
                })
                .and_then(|t| {
                    self.insert(
                        &m.header.frame_id,
                        &m.child_frame_id,
                        m.header.stamp.as_nanos(),
                        t,
                        is_static,
                    )
                });
            if let Err(e) = r {
                errors.push(e);
            }
        }
        errors
    }

    /// `frame`, its parent, … up to the root.
    fn ancestors<'a>(&'a self, frame: &'a str) -> Vec<&'a str> {
        let mut out = vec![frame];
        let mut cur = frame;
        while let Some(e) = self.edges.get(cur) {
            cur = &e.parent;
            if out.contains(&cur) {
                break;
            }
            out.push(cur);
        }
        out
    }

    /// The sample of edge `child` at `t`.
    fn sample(&self, child: &str, t: i64) -> Result<Transform3, TfError> {
        let Some(e) = self.edges.get(child) else {
            return Err(TfError::UnknownFrame(child.to_string()));
        };
        let (Some(&(t0, first)), Some(&(t1, last))) = (e.history.front(), e.history.back()) else {
            return Err(TfError::UnknownFrame(child.to_string()));
        };
        if e.is_static {
            return Ok(last);
        }
        if t < t0 {
            return Err(TfError::TooOld {
                parent: e.parent.clone(),
                child: child.to_string(),
                requested: secs(t),
                oldest: secs(t0),
            });
        }
        if t >= t1 {
            if t - t1 <= self.tolerance_nanos {
                return Ok(last);
            }
            return Err(TfError::InFuture {
                parent: e.parent.clone(),
                child: child.to_string(),
                requested: secs(t),
                newest: secs(t1),
                ahead: secs(t - t1),
                tolerance: secs(self.tolerance_nanos),
            });
        }
        if t == t0 {
            return Ok(first);
        }
        let i = e.history.partition_point(|(s, _)| *s <= t);
        // t0 < t < t1, so 1 <= i < len.
        let (ta, a) = e.history[i - 1];
        let (tb, b) = e.history[i];
        let s = (t - ta) as f64 / (tb - ta) as f64;
        Ok(interpolate(&a, &b, s))
    }

    /// `target_T_source` at `time`: maps coordinates in `source` into `target`.
    pub fn lookup(
        &self,
        target: &str,
        source: &str,
        time: LookupTime,
    ) -> Result<Transform3, TfError> {
        let (target, source) = (strip(target), strip(source));
        for f in [target, source] {
            if !self.knows(f) {
                return Err(TfError::UnknownFrame(f.to_string()));
            }
        }
        if target == source {
            return Ok(Transform3::identity());
        }
        let up_s = self.ancestors(source);
        let up_t = self.ancestors(target);
        let Some(common) = up_s.iter().find(|f| up_t.contains(f)).copied() else {
            return Err(TfError::NoPath {
                target: target.to_string(),
                source_frame: source.to_string(),
            });
        };
        let chain_s: Vec<&str> = up_s.iter().take_while(|f| **f != common).copied().collect();
        let chain_t: Vec<&str> = up_t.iter().take_while(|f| **f != common).copied().collect();

        let t = match time {
            LookupTime::At(t) => t,
            LookupTime::Latest => chain_s
                .iter()
                .chain(chain_t.iter())
                .filter_map(|c| self.edges.get(*c))
                .filter(|e| !e.is_static)
                .filter_map(|e| e.history.back().map(|(t, _)| *t))
                .min()
                .unwrap_or(0),
        };
        // common_T_source = T(common, a_k) … T(a_1, source)
        let mut common_t_source = Transform3::identity();
        for child in &chain_s {
            common_t_source = self.sample(child, t)? * common_t_source;
        }
        let mut common_t_target = Transform3::identity();
        for child in &chain_t {
            common_t_target = self.sample(child, t)? * common_t_target;
        }
        Ok(common_t_target.inverse() * common_t_source)
    }

    /// [`Self::lookup`] reduced to the plane (x, y, yaw).
    pub fn lookup_pose2(
        &self,
        target: &str,
        source: &str,
        time: LookupTime,
    ) -> Result<Pose2, TfError> {
        self.lookup(target, source, time).map(|t| to_pose2(&t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    const S: i64 = 1_000_000_000;

    fn planar(x: f64, y: f64, yaw: f64) -> Transform3 {
        Transform3::new(Vector3::new(x, y, 0.0), Vector3::new(0.0, 0.0, yaw))
    }

    fn close(p: Pose2, x: f64, y: f64, yaw: f64) {
        assert!(
            (p.x - x).abs() < 1e-9 && (p.y - y).abs() < 1e-9 && (p.yaw - yaw).abs() < 1e-9,
            "{p:?} != ({x}, {y}, {yaw})"
        );
    }

    /// map -> odom (static identity), odom -> base_link (moving), base_link -> laser (static).
    fn robot() -> TfBuffer {
        let mut b = TfBuffer::new(10.0, 0.1);
        b.insert("map", "odom", 0, planar(0.0, 0.0, 0.0), true)
            .unwrap();
        b.insert("odom", "base_link", S, planar(1.0, 0.0, 0.0), false)
            .unwrap();
        b.insert(
            "odom",
            "base_link",
            2 * S,
            planar(2.0, 2.0, FRAC_PI_2),
            false,
        )
        .unwrap();
        b.insert(
            "base_link",
            "laser_front",
            0,
            planar(0.45, 0.30, FRAC_PI_2 / 2.0),
            true,
        )
        .unwrap();
        b
    }

    #[test]
    fn interpolates_translation_linearly_and_yaw_by_slerp() {
        let b = robot();
        let p = b
            .lookup_pose2("odom", "base_link", LookupTime::At(S + S / 2))
            .unwrap();
        close(p, 1.5, 1.0, FRAC_PI_2 / 2.0);
        let p = b
            .lookup_pose2("odom", "base_link", LookupTime::At(S))
            .unwrap();
        close(p, 1.0, 0.0, 0.0);
    }

    #[test]
    fn chains_through_the_tree_both_ways() {
        let b = robot();
        // Laser origin in map at t = 2: base at (2, 2) facing +y; laser offset (0.45, 0.30)
        // rotated by 90° is (−0.30, 0.45).
        let p = b
            .lookup_pose2("map", "laser_front", LookupTime::At(2 * S))
            .unwrap();
        close(p, 2.0 - 0.30, 2.0 + 0.45, FRAC_PI_2 + FRAC_PI_2 / 2.0);
        // The inverse lookup maps it back.
        let fwd = b
            .lookup("map", "laser_front", LookupTime::At(2 * S))
            .unwrap();
        let inv = b
            .lookup("laser_front", "map", LookupTime::At(2 * S))
            .unwrap();
        let id = fwd * inv;
        assert!(id.translation.vector.norm() < 1e-9 && id.rotation.angle() < 1e-9);
        // A point 1 m ahead of the laser, in map.
        let pt = fwd.transform_point(&nalgebra::Point3::new(1.0, 0.0, 0.0));
        let a = FRAC_PI_2 + FRAC_PI_2 / 2.0;
        assert!((pt.x - (1.70 + a.cos())).abs() < 1e-9 && (pt.y - (2.45 + a.sin())).abs() < 1e-9);
        // Same frame is the identity.
        assert_eq!(
            b.lookup("odom", "/odom", LookupTime::Latest).unwrap(),
            Transform3::identity()
        );
    }

    #[test]
    fn latest_is_the_newest_common_time() {
        let b = robot();
        let p = b
            .lookup_pose2("map", "base_link", LookupTime::Latest)
            .unwrap();
        close(p, 2.0, 2.0, FRAC_PI_2);
    }

    #[test]
    fn errors_are_typed() {
        let mut b = robot();
        assert_eq!(
            b.lookup("map", "nowhere", LookupTime::Latest).unwrap_err(),
            TfError::UnknownFrame("nowhere".into())
        );
        b.insert("world", "other", 0, planar(0.0, 0.0, 0.0), true)
            .unwrap();
        assert!(matches!(
            b.lookup("map", "other", LookupTime::Latest).unwrap_err(),
            TfError::NoPath { .. }
        ));
        assert!(matches!(
            b.lookup("map", "base_link", LookupTime::At(S / 2))
                .unwrap_err(),
            TfError::TooOld { .. }
        ));
        // Within the tolerance the newest sample is held; beyond it is an error.
        assert!(b
            .lookup("map", "base_link", LookupTime::At(2 * S + S / 20))
            .is_ok());
        let e = b
            .lookup("map", "base_link", LookupTime::At(3 * S))
            .unwrap_err();
        match e {
            TfError::InFuture { ahead, .. } => assert!((ahead - 1.0).abs() < 1e-9),
            other => panic!("{other}"),
        }
        // Static edges are valid at any time.
        assert!(b.lookup("odom", "map", LookupTime::At(1000 * S)).is_ok());
    }

    #[test]
    fn bad_inserts_are_refused() {
        let mut b = robot();
        assert!(b.insert("a", "a", 0, planar(0.0, 0.0, 0.0), false).is_err());
        // base_link -> map would close a loop.
        assert!(b
            .insert("laser_front", "map", 0, planar(0.0, 0.0, 0.0), false)
            .is_err());
        let mut m = TransformStamped::default();
        m.header.frame_id = "odom".into();
        m.child_frame_id = "x".into();
        m.transform.rotation = folla_msgs::geometry_msgs::Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 0.0,
        };
        assert_eq!(b.insert_msgs(&[m.clone()], false).len(), 1);
        m.transform.rotation = folla_msgs::geometry_msgs::Quaternion::IDENTITY;
        m.transform.translation.x = f64::NAN;
        assert_eq!(b.insert_msgs(&[m], false).len(), 1);
        assert!(!b.frames().contains(&"x".to_string()));
    }

    #[test]
    fn old_samples_are_pruned_and_out_of_order_inserts_sorted() {
        let mut b = TfBuffer::new(1.0, 0.0);
        b.insert("odom", "base", 3 * S, planar(3.0, 0.0, 0.0), false)
            .unwrap();
        b.insert("odom", "base", S, planar(1.0, 0.0, 0.0), false)
            .unwrap();
        b.insert("odom", "base", 2 * S + S / 2, planar(2.5, 0.0, 0.0), false)
            .unwrap();
        // The sample at 1 s is more than 1 s older than the newest: pruned.
        assert!(matches!(
            b.lookup("odom", "base", LookupTime::At(2 * S)).unwrap_err(),
            TfError::TooOld { .. }
        ));
        let p = b
            .lookup_pose2("odom", "base", LookupTime::at_secs(2.75))
            .unwrap();
        close(p, 2.75, 0.0, 0.0);
    }

    #[test]
    fn messages_feed_the_buffer() {
        use folla_msgs::{quaternion, Time};
        let mut m = TransformStamped::default();
        m.header.frame_id = "/odom".into();
        m.header.stamp = Time::from_seconds(5.0);
        m.child_frame_id = "base_link".into();
        m.transform.translation.x = 1.0;
        m.transform.rotation = quaternion::from_yaw(0.3);
        let mut b = TfBuffer::default();
        assert!(b.insert_msgs(&[m], false).is_empty());
        let p = b
            .lookup_pose2("odom", "base_link", LookupTime::at_secs(5.0))
            .unwrap();
        close(p, 1.0, 0.0, 0.3);
        assert_eq!(
            b.frames(),
            vec!["base_link".to_string(), "odom".to_string()]
        );
    }
}
