//! The impaired link of `folla_link`, as a sans-IO model: what happens to each frame that
//! enters one direction of the link (lost, or due for delivery at some time).
//!
//! Each direction draws, from its own seeded generator, a loss decision (probability
//! `loss`) and a delay uniform in `delay ± jitter`. Frames never overtake each other: a frame
//! whose drawn delay would bring it out before the frame ahead of it waits for that one, as
//! in the FIFO queue of a real radio link. So the delays are jittered but the order is kept;
//! under bursts the delays lean a little above their mean.
//!
//! ```
//! use folla_tools::link::{Impairment, LinkDirection};
//!
//! let imp = Impairment::new(0.020, 0.010, 0.02).unwrap();
//! let mut dir = LinkDirection::new(imp, 7);
//! let due: Vec<f64> = (0..100).filter_map(|i| dir.admit(i as f64 * 0.001)).collect();
//! assert!(due.windows(2).all(|w| w[0] <= w[1]));
//! ```

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

/// A bad impairment.
#[derive(Debug, Error, PartialEq)]
pub enum ImpairmentError {
    #[error("delay: {0} s is not a finite delay ≥ 0")]
    Delay(f64),
    #[error("jitter: {jitter} s must be finite, ≥ 0 and at most the delay ({delay} s)")]
    Jitter { jitter: f64, delay: f64 },
    #[error("loss: {0} is not a probability in [0, 1]")]
    Loss(f64),
}

/// Delay, jitter and loss of one direction of the link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impairment {
    /// Mean one-way delay, s.
    pub delay: f64,
    /// Half-width of the uniform delay spread, s (≤ delay).
    pub jitter: f64,
    /// Probability that a frame is lost.
    pub loss: f64,
}

impl Impairment {
    /// Checked: delay ≥ 0, 0 ≤ jitter ≤ delay, loss in [0, 1].
    pub fn new(delay: f64, jitter: f64, loss: f64) -> Result<Self, ImpairmentError> {
        if !(delay.is_finite() && delay >= 0.0) {
            return Err(ImpairmentError::Delay(delay));
        }
        if !(jitter.is_finite() && (0.0..=delay).contains(&jitter)) {
            return Err(ImpairmentError::Jitter { jitter, delay });
        }
        if !(0.0..=1.0).contains(&loss) {
            return Err(ImpairmentError::Loss(loss));
        }
        Ok(Self {
            delay,
            jitter,
            loss,
        })
    }

    /// A link that passes everything at once.
    pub fn none() -> Self {
        Self {
            delay: 0.0,
            jitter: 0.0,
            loss: 0.0,
        }
    }
}

/// What one direction has done so far.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DirectionStats {
    /// Frames that entered.
    pub frames: u64,
    /// Frames the model dropped.
    pub lost: u64,
    /// Sum of the delays given to the frames not lost, s.
    pub delay_sum: f64,
    /// Largest delay given, s.
    pub delay_max: f64,
}

impl DirectionStats {
    /// Mean delay of the delivered frames, s (0 with none).
    pub fn mean_delay(&self) -> f64 {
        let delivered = self.frames - self.lost;
        if delivered == 0 {
            0.0
        } else {
            self.delay_sum / delivered as f64
        }
    }
}

/// One direction of the link.
#[derive(Debug, Clone)]
pub struct LinkDirection {
    imp: Impairment,
    rng: ChaCha8Rng,
    /// When the last frame admitted is due, s.
    last_due: f64,
    stats: DirectionStats,
}

impl LinkDirection {
    /// A direction with its own generator seeded by `seed`.
    pub fn new(imp: Impairment, seed: u64) -> Self {
        Self {
            imp,
            rng: ChaCha8Rng::seed_from_u64(seed),
            last_due: f64::NEG_INFINITY,
            stats: DirectionStats::default(),
        }
    }

    /// A frame entering at `now` (s, any monotonic origin): `None` if it is lost, else the
    /// time it is due at the other end, never before the frame admitted before it.
    pub fn admit(&mut self, now: f64) -> Option<f64> {
        self.stats.frames += 1;
        let lost = self.imp.loss > 0.0 && self.rng.gen_bool(self.imp.loss);
        let spread = if self.imp.jitter > 0.0 {
            self.rng.gen_range(-self.imp.jitter..=self.imp.jitter)
        } else {
            0.0
        };
        if lost {
            self.stats.lost += 1;
            return None;
        }
        let due = (now + self.imp.delay + spread).max(self.last_due);
        self.last_due = due;
        let delay = due - now;
        self.stats.delay_sum += delay;
        self.stats.delay_max = self.stats.delay_max.max(delay);
        Some(due)
    }

    /// What it has done so far.
    pub fn stats(&self) -> DirectionStats {
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wifi() -> Impairment {
        Impairment::new(0.020, 0.010, 0.02).unwrap()
    }

    #[test]
    fn sparse_frames_get_the_delay_spread_and_the_loss() {
        let mut dir = LinkDirection::new(wifi(), 1);
        let n = 20_000;
        let mut delays = Vec::new();
        for i in 0..n {
            let now = i as f64 * 0.1;
            if let Some(due) = dir.admit(now) {
                delays.push(due - now);
            }
        }
        let lost = n - delays.len();
        let loss = lost as f64 / n as f64;
        assert!((0.015..0.025).contains(&loss), "loss {loss}");
        let mean = delays.iter().sum::<f64>() / delays.len() as f64;
        assert!((mean - 0.020).abs() < 0.0005, "mean {mean}");
        let min = delays.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = delays.iter().cloned().fold(0.0, f64::max);
        assert!((0.010..0.0105).contains(&min), "min {min}");
        assert!(max <= 0.030 && max > 0.0295, "max {max}");
        assert_eq!(dir.stats().lost as usize, lost);
        assert!((dir.stats().mean_delay() - mean).abs() < 1e-9);
    }

    #[test]
    fn a_burst_keeps_its_order() {
        let mut dir = LinkDirection::new(wifi(), 2);
        let due: Vec<f64> = (0..5000)
            .filter_map(|i| dir.admit(i as f64 * 0.0001))
            .collect();
        assert!(due.windows(2).all(|w| w[0] <= w[1]));
        // Held back behind slower frames, never early.
        let stats = dir.stats();
        assert!(stats.mean_delay() >= 0.020, "{stats:?}");
        assert!(stats.delay_max <= 0.030 + 1e-12, "{stats:?}");
    }

    #[test]
    fn the_same_seed_gives_the_same_link() {
        let run = |seed| {
            let mut dir = LinkDirection::new(wifi(), seed);
            (0..1000)
                .map(|i| dir.admit(i as f64 * 0.01))
                .collect::<Vec<_>>()
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }

    #[test]
    fn no_impairment_passes_everything_at_once() {
        let mut dir = LinkDirection::new(Impairment::none(), 5);
        for i in 0..100 {
            assert_eq!(dir.admit(i as f64), Some(i as f64));
        }
    }

    #[test]
    fn bad_impairments_are_refused() {
        assert_eq!(
            Impairment::new(-0.1, 0.0, 0.0),
            Err(ImpairmentError::Delay(-0.1))
        );
        assert!(matches!(
            Impairment::new(0.01, 0.02, 0.0),
            Err(ImpairmentError::Jitter { .. })
        ));
        assert_eq!(
            Impairment::new(0.01, 0.0, 1.5),
            Err(ImpairmentError::Loss(1.5))
        );
        assert!(Impairment::new(f64::NAN, 0.0, 0.0).is_err());
    }
}
