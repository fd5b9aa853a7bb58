//! The priority queue Q of inconsistent nodes: an indexed binary min-heap with
//! decrease/increase-key and removal, positions kept per node id.
//!
//! Order: Otte & Frazzoli's key `(min(g, lmc), g)` lexicographically (docs/thesis.md; the
//! thesis's eq. 3.7 only gives the first component), then the node id, so that equal keys
//! pop in a deterministic order.

use super::graph::NodeId;
use std::cmp::Ordering;

/// A queue key `(min(g, lmc), g)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Key(pub f64, pub f64);

impl Key {
    /// Strict lexicographic "less than" (`keyLess` of figure 3.6). Keys never hold NaN.
    pub fn less(&self, other: &Key) -> bool {
        self.0 < other.0 || (self.0 == other.0 && self.1 < other.1)
    }

    fn cmp_with_id(&self, a: NodeId, other: &Key, b: NodeId) -> Ordering {
        self.0
            .total_cmp(&other.0)
            .then(self.1.total_cmp(&other.1))
            .then(a.cmp(&b))
    }
}

const ABSENT: u32 = u32::MAX;

#[derive(Debug, Clone, Default)]
pub struct Queue {
    heap: Vec<(Key, NodeId)>,
    pos: Vec<u32>,
}

impl Queue {
    pub fn len(&self) -> usize {
        self.heap.len()
    }

    pub fn is_empty(&self) -> bool {
        self.heap.is_empty()
    }

    pub fn contains(&self, v: NodeId) -> bool {
        self.pos.get(v as usize).is_some_and(|&p| p != ABSENT)
    }

    pub fn peek(&self) -> Option<(Key, NodeId)> {
        self.heap.first().copied()
    }

    /// Inserts `v`, or moves it to its new key when already queued (`verifyQueue`).
    pub fn push_or_update(&mut self, v: NodeId, key: Key) {
        if self.pos.len() <= v as usize {
            self.pos.resize(v as usize + 1, ABSENT);
        }
        let p = self.pos[v as usize];
        if p == ABSENT {
            self.heap.push((key, v));
            let i = self.heap.len() - 1;
            self.pos[v as usize] = i as u32;
            self.sift_up(i);
        } else {
            let i = p as usize;
            self.heap[i].0 = key;
            self.sift_up(i);
            let i = self.pos[v as usize] as usize;
            self.sift_down(i);
        }
    }

    pub fn pop(&mut self) -> Option<NodeId> {
        let (_, v) = *self.heap.first()?;
        self.remove(v);
        Some(v)
    }

    /// Removes `v` if queued.
    pub fn remove(&mut self, v: NodeId) {
        if !self.contains(v) {
            return;
        }
        let i = self.pos[v as usize] as usize;
        let last = self.heap.len() - 1;
        self.swap(i, last);
        self.heap.pop();
        self.pos[v as usize] = ABSENT;
        if i < self.heap.len() {
            self.sift_up(i);
            let i = self.pos[self.heap[i].1 as usize] as usize;
            self.sift_down(i);
        }
    }

    /// Queued node ids (heap order; for checks only).
    pub fn members(&self) -> impl Iterator<Item = NodeId> + '_ {
        self.heap.iter().map(|(_, v)| *v)
    }

    fn less(&self, i: usize, j: usize) -> bool {
        let (ki, vi) = &self.heap[i];
        let (kj, vj) = &self.heap[j];
        ki.cmp_with_id(*vi, kj, *vj) == Ordering::Less
    }

    fn swap(&mut self, i: usize, j: usize) {
        self.heap.swap(i, j);
        self.pos[self.heap[i].1 as usize] = i as u32;
        self.pos[self.heap[j].1 as usize] = j as u32;
    }

    fn sift_up(&mut self, mut i: usize) {
        while i > 0 {
            let parent = (i - 1) / 2;
            if self.less(i, parent) {
                self.swap(i, parent);
                i = parent;
            } else {
                break;
            }
        }
    }

    fn sift_down(&mut self, mut i: usize) {
        loop {
            let (l, r) = (2 * i + 1, 2 * i + 2);
            let mut m = i;
            if l < self.heap.len() && self.less(l, m) {
                m = l;
            }
            if r < self.heap.len() && self.less(r, m) {
                m = r;
            }
            if m == i {
                break;
            }
            self.swap(i, m);
            i = m;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn behaves_like_a_sorted_map(ops in prop::collection::vec((0u32..20, 0u8..3, 0.0f64..10.0), 1..200)) {
            let mut q = Queue::default();
            let mut model: Vec<Option<f64>> = vec![None; 20];
            for (v, op, k) in ops {
                match op {
                    0 => { q.push_or_update(v, Key(k, k)); model[v as usize] = Some(k); }
                    1 => { q.remove(v); model[v as usize] = None; }
                    _ => {
                        let want = model.iter().enumerate()
                            .filter_map(|(i, k)| k.map(|k| (k, i as u32)))
                            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                        let got = q.pop();
                        prop_assert_eq!(got, want.map(|w| w.1));
                        if let Some((_, i)) = want { model[i as usize] = None; }
                    }
                }
                prop_assert_eq!(q.len(), model.iter().filter(|m| m.is_some()).count());
            }
        }
    }

    #[test]
    fn key_less_is_lexicographic() {
        assert!(Key(1.0, 5.0).less(&Key(2.0, 0.0)));
        assert!(Key(1.0, 1.0).less(&Key(1.0, f64::INFINITY)));
        assert!(!Key(1.0, 1.0).less(&Key(1.0, 1.0)));
    }
}
