//! The queue of train pairs: the next event of every pair of neighbouring trains.
//!
//! A train `a` files, under its id, the next event of the pair `(a, next(a))`: their
//! collision or the failure of a certificate that could change `a`'s top or `next(a)`'s
//! bottom. The queue is a tournament tree over train ids (the fast engine's layout,
//! [`crate::engine::fast`]: power-of-two leaves, each node the `(time, id)` winner of
//! its subtree, ties to the smaller id), updated one leaf at a time with the winner
//! carried up and the climb stopped where a node comes out unchanged. Train ids are
//! recycled, so it has as many leaves as there were trains at the peak (hundreds to a few
//! thousand after the hand-off from the fast engine); it doubles when an id does not fit.

/// A filed event: the time's IEEE bits (times are never negative, so the bits order
/// like the times, `+inf` last) and the train id.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Node {
    bits: u64,
    id: u32,
}

const NEVER: Node = Node {
    bits: 0x7FF0_0000_0000_0000, // +inf
    id: u32::MAX,
};

/// The earlier of two nodes, ties to the smaller id. Which one wins is a coin toss, so
/// the choice is a conditional move (`select_unpredictable` on integers), not a branch.
#[inline(always)]
fn play(a: Node, b: Node) -> Node {
    let take = b.bits < a.bits || (b.bits == a.bits && b.id < a.id);
    Node {
        bits: std::hint::select_unpredictable(take, b.bits, a.bits),
        id: std::hint::select_unpredictable(take, b.id, a.id),
    }
}

#[derive(Debug, Clone)]
pub(crate) struct PairQueue {
    /// Number of leaves, a power of two; leaf of id `i` is node `p + i`.
    p: usize,
    node: Vec<Node>,
}

impl PairQueue {
    /// A queue for ids `0..capacity`, every one at `+inf`.
    pub(crate) fn new(capacity: usize) -> PairQueue {
        let p = capacity.max(2).next_power_of_two();
        PairQueue {
            p,
            node: vec![NEVER; 2 * p],
        }
    }

    /// Files `time` under `id` (growing the queue if needed).
    #[inline]
    pub(crate) fn set(&mut self, id: u32, time: f64) {
        let i = id as usize;
        if i >= self.p {
            self.grow(i + 1);
        }
        let cur = if time == f64::INFINITY {
            NEVER
        } else {
            Node {
                bits: time.to_bits(),
                id,
            }
        };
        let node = &mut self.node[..];
        // `node.len()` is a power of two: masked indices need no bounds checks
        let m = node.len() - 1;
        let mut v = self.p + i;
        let mut cur = cur;
        node[v & m] = cur;
        while v > 1 {
            cur = play(cur, node[(v ^ 1) & m]);
            v >>= 1;
            let old = std::mem::replace(&mut node[v & m], cur);
            // Unchanged, and not won by `id` before (whose time may have changed):
            // nothing above changes either.
            if old == cur && old.id != id {
                break;
            }
        }
    }

    fn grow(&mut self, n: usize) {
        let p = n.next_power_of_two();
        let mut node = vec![NEVER; 2 * p];
        node[p..p + self.p].copy_from_slice(&self.node[self.p..]);
        for v in (1..p).rev() {
            node[v] = play(node[2 * v], node[2 * v + 1]);
        }
        self.p = p;
        self.node = node;
    }

    /// The time filed under `id` (debug checks).
    #[cfg(debug_assertions)]
    pub(crate) fn get(&self, id: u32) -> f64 {
        f64::from_bits(self.node[self.p + id as usize].bits)
    }

    /// The earliest `(time, id)`, ties to the smaller id.
    #[inline]
    pub(crate) fn min(&self) -> (f64, u32) {
        let top = self.node[1];
        (f64::from_bits(top.bits), top.id)
    }

    pub(crate) fn bytes(&self) -> usize {
        self.node.capacity() * std::mem::size_of::<Node>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn grows_and_orders() {
        let mut q = PairQueue::new(2);
        q.set(1, 5.0);
        q.set(0, 7.0);
        assert_eq!(q.min(), (5.0, 1));
        q.set(9, 3.0);
        assert_eq!(q.min(), (3.0, 9));
        q.set(9, f64::INFINITY);
        q.set(0, 5.0);
        assert_eq!(q.min(), (5.0, 0));
    }

    /// Random updates with ties, against a linear scan.
    #[test]
    fn tracks_the_minimum() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let mut q = PairQueue::new(3);
        let mut times = vec![f64::INFINITY; 40];
        for _ in 0..5000 {
            let id = rng.random_range(0..40u32);
            let t = if rng.random_bool(0.2) {
                f64::INFINITY
            } else {
                f64::from(rng.random_range(0..10))
            };
            times[id as usize] = t;
            q.set(id, t);
            let best = (0..40)
                .min_by(|&a, &b| times[a].total_cmp(&times[b]).then(a.cmp(&b)))
                .unwrap_or(0);
            if times[best] == f64::INFINITY {
                assert_eq!(q.min().0, f64::INFINITY);
            } else {
                assert_eq!(q.min(), (times[best], best as u32));
            }
        }
    }
}
