//! One arena for the storage of every train.
//!
//! A train lives in a **block** of `p = 2^c` slots ("class" `c`): its ghosts (plus the
//! two sentinels of [`super::envelope`]), the internal nodes and velocity ranges of its
//! kinetic tournament (`p` entries, the first unused), the occupancy bits of the slots,
//! and the bitset of its members' keys ([`super::crossings`], `max(64, 4p)` bits).
//! Blocks of one class sit side by side in a handful of vectors per class and are
//! recycled through a free list, so creating, growing, merging and freeing trains does
//! not allocate once the arena has reached its working size, and a train's data is
//! contiguous. As trains grow the small classes empty out: [`Arena::compact`] moves the
//! live blocks of each class to its front and gives the rest back, so memory follows
//! the live trains rather than the peak of each class.

use super::envelope::{Envelope, Ghost, Node, Range, SCAN_SLOTS, TOP_SENTINEL};

/// Classes `0..CLASSES`: blocks of up to `2^(CLASSES - 1)` slots.
const CLASSES: usize = 24;

/// Where a train's storage is: its class and its index among the blocks of that class.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Block {
    pub(crate) class: u8,
    pub(crate) index: u32,
}

impl Block {
    /// Its number of slots.
    #[inline(always)]
    pub(crate) fn p(self) -> usize {
        1 << self.class
    }
}

/// Reserves room for `total` elements in `v` when it is full.
fn grow<T>(v: &mut Vec<T>, total: usize) {
    if v.capacity() < total && v.len() == v.capacity() {
        v.reserve_exact(total - v.len());
    }
}

/// Bytes of one block of `p` slots.
fn block_bytes(p: usize) -> usize {
    (p + 2) * size_of::<Ghost>()
        + p * (size_of::<Node>() + size_of::<Range>())
        + (p.div_ceil(64) + key_words(p)) * 8
}

/// Words of the key bitset of a block of `p` slots.
#[inline(always)]
pub(crate) fn key_words(p: usize) -> usize {
    (p / 16).max(1)
}

#[derive(Debug, Clone, Default)]
struct Class {
    ghosts: Vec<Ghost>,
    nodes: Vec<Node>,
    range: Vec<Range>,
    used: Vec<u64>,
    keys: Vec<u64>,
    free: Vec<u32>,
    blocks: u32,
}

/// The storage of every train (see the module docs).
#[derive(Debug, Clone)]
pub(crate) struct Arena {
    classes: Vec<Class>,
}

impl Arena {
    pub(crate) fn new() -> Arena {
        Arena {
            classes: vec![Class::default(); CLASSES],
        }
    }

    /// The class for a train of `m` members: room for half as many more; a single ghost
    /// gets a block of one slot (early on nearly every train is one ghost, and a block of
    /// two would take 1.9 MB more at N = 20000; a join grows it by copying).
    pub(crate) fn class_for(m: usize) -> u8 {
        if m == 1 {
            return 0;
        }
        let want = (m + m / 2 + 1).next_power_of_two();
        want.trailing_zeros() as u8
    }

    /// A cleared block of `class` (every slot empty, no keys).
    pub(crate) fn alloc(&mut self, class: u8) -> Block {
        let p = 1usize << class;
        let c = &mut self.classes[class as usize];
        let index = match c.free.pop() {
            Some(i) => i,
            None => {
                let i = c.blocks;
                c.blocks += 1;
                // grow by a quarter, not by doubling: capacity beyond the blocks in use
                // is memory no train holds
                let blocks = c.blocks as usize;
                let want = |v: usize| (blocks + blocks / 4 + 1) * v;
                grow(&mut c.ghosts, want(p + 2));
                grow(&mut c.nodes, want(p));
                grow(&mut c.range, want(p));
                grow(&mut c.used, want(p.div_ceil(64)));
                grow(&mut c.keys, want(key_words(p)));
                c.ghosts.resize(c.ghosts.len() + p + 2, TOP_SENTINEL);
                c.nodes.resize(
                    c.nodes.len() + p,
                    Node {
                        tv: f64::INFINITY,
                        bv: f64::INFINITY,
                        top: 0,
                        bot: 0,
                    },
                );
                c.range.resize(c.range.len() + p, Range::EMPTY);
                c.used.resize(c.used.len() + p.div_ceil(64), 0);
                c.keys.resize(c.keys.len() + key_words(p), 0);
                i
            }
        };
        let b = Block { class, index };
        let (mut env, keys) = self.parts(b);
        env.clear();
        keys.fill(0);
        b
    }

    /// Moves block `b` to a block of twice as many slots and gives `b` back: slot `i`
    /// becomes slot `2i` and the tree is copied, not rebuilt. Node `v < p` of the new
    /// tree covers exactly the ghosts old node `v` covered (the new bottom level pairs
    /// each old slot with an empty one), so every winner and validity carries over with
    /// slot numbers doubled; the nodes above the new leaves are the old leaves. A small
    /// block ([`SCAN_SLOTS`]) keeps no winners below its root, so a tree grown from one
    /// is built at `now`.
    pub(crate) fn grow(&mut self, b: Block, now: f64) -> Block {
        let nb = self.alloc(b.class + 1);
        let (p, q) = (b.p(), nb.p());
        let (lo, hi) = self.classes.split_at_mut(nb.class as usize);
        let (src, dst) = (&lo[b.class as usize], &mut hi[0]);
        let (i, j) = (b.index as usize, nb.index as usize);
        let remap = |s: u32| -> u32 {
            if (s as usize) < p {
                2 * s
            } else {
                s - p as u32 + q as u32
            }
        };
        let sg = &src.ghosts[i * (p + 2)..(i + 1) * (p + 2)];
        let dg = &mut dst.ghosts[j * (q + 2)..(j + 1) * (q + 2)];
        let suw = p.div_ceil(64);
        let su = &src.used[i * suw..(i + 1) * suw];
        let duw = q.div_ceil(64);
        let du = &mut dst.used[j * duw..(j + 1) * duw];
        let sn = &src.nodes[i * p..(i + 1) * p];
        let dn = &mut dst.nodes[j * q..(j + 1) * q];
        let sr = &src.range[i * p..(i + 1) * p];
        let dr = &mut dst.range[j * q..(j + 1) * q];
        for v in 1..p {
            let n = sn[v];
            dn[v] = Node {
                top: remap(n.top),
                bot: remap(n.bot),
                ..n
            };
            dr[v] = sr[v];
        }
        for k in 0..p {
            if su[k / 64] >> (k % 64) & 1 == 1 {
                dg[2 * k] = sg[k];
                du[(2 * k) / 64] |= 1 << ((2 * k) % 64);
                dn[p + k] = Node {
                    tv: f64::INFINITY,
                    bv: f64::INFINITY,
                    top: 2 * k as u32,
                    bot: 2 * k as u32,
                };
                dr[p + k] = Range {
                    lo: sg[k].u,
                    hi: sg[k].u,
                };
            }
        }
        let (skw, dkw) = (key_words(p), key_words(q));
        dst.keys[j * dkw..j * dkw + skw].copy_from_slice(&src.keys[i * skw..(i + 1) * skw]);
        self.release(b);
        if p <= SCAN_SLOTS {
            self.envelope(nb).build(now);
        }
        nb
    }

    /// Gives block `b` back.
    pub(crate) fn release(&mut self, b: Block) {
        self.classes[b.class as usize].free.push(b.index);
    }

    /// The envelope of block `b` and its key bitset, borrowed together.
    pub(crate) fn parts(&mut self, b: Block) -> (Envelope<'_>, &mut [u64]) {
        let p = b.p();
        let i = b.index as usize;
        let c = &mut self.classes[b.class as usize];
        let kw = key_words(p);
        let uw = p.div_ceil(64);
        (
            Envelope {
                p,
                ghosts: &mut c.ghosts[i * (p + 2)..(i + 1) * (p + 2)],
                nodes: &mut c.nodes[i * p..(i + 1) * p],
                range: &mut c.range[i * p..(i + 1) * p],
                used: &mut c.used[i * uw..(i + 1) * uw],
            },
            &mut c.keys[i * kw..(i + 1) * kw],
        )
    }

    /// The envelope of block `b`.
    pub(crate) fn envelope(&mut self, b: Block) -> Envelope<'_> {
        self.parts(b).0
    }

    /// The key bitset of block `b`.
    #[cfg(debug_assertions)]
    pub(crate) fn key_bits(&self, b: Block) -> &[u64] {
        let kw = key_words(b.p());
        let i = b.index as usize;
        &self.classes[b.class as usize].keys[i * kw..(i + 1) * kw]
    }

    /// The root node of block `b`'s tournament (for `p = 1`, its only leaf).
    #[inline(always)]
    pub(crate) fn root(&self, b: Block) -> Node {
        let c = &self.classes[b.class as usize];
        if b.class == 0 {
            let used = c.used[b.index as usize] & 1 == 1;
            let (top, bot) = if used { (0, 0) } else { (1, 2) };
            Node {
                tv: f64::INFINITY,
                bv: f64::INFINITY,
                top,
                bot,
            }
        } else {
            c.nodes[b.index as usize * b.p() + 1]
        }
    }

    /// The velocity range of block `b`'s members.
    #[inline(always)]
    pub(crate) fn range(&self, b: Block) -> Range {
        let c = &self.classes[b.class as usize];
        if b.class == 0 {
            if c.used[b.index as usize] & 1 == 1 {
                let u = c.ghosts[b.index as usize * 3].u;
                Range { lo: u, hi: u }
            } else {
                Range::EMPTY
            }
        } else {
            c.range[b.index as usize * b.p() + 1]
        }
    }

    /// Bytes in free blocks and in all blocks (by length, not capacity).
    pub(crate) fn usage(&self) -> (usize, usize) {
        let mut free = 0;
        let mut all = 0;
        for (k, c) in self.classes.iter().enumerate() {
            let per = block_bytes(1 << k);
            free += c.free.len() * per;
            all += c.blocks as usize * per;
        }
        (free, all)
    }

    /// Moves the live blocks of every class to its front, in the order of `blocks`
    /// (every live block exactly once, updated in place), and gives the storage of the
    /// free ones back.
    pub(crate) fn compact<'a>(&mut self, blocks: impl Iterator<Item = &'a mut Block>) {
        let mut fresh: Vec<Class> = vec![Class::default(); CLASSES];
        for b in blocks {
            let p = b.p();
            let (uw, kw) = (p.div_ceil(64), key_words(p));
            let i = b.index as usize;
            let old = &self.classes[b.class as usize];
            let new = &mut fresh[b.class as usize];
            new.ghosts
                .extend_from_slice(&old.ghosts[i * (p + 2)..(i + 1) * (p + 2)]);
            new.nodes.extend_from_slice(&old.nodes[i * p..(i + 1) * p]);
            new.range.extend_from_slice(&old.range[i * p..(i + 1) * p]);
            new.used.extend_from_slice(&old.used[i * uw..(i + 1) * uw]);
            new.keys.extend_from_slice(&old.keys[i * kw..(i + 1) * kw]);
            b.index = new.blocks;
            new.blocks += 1;
        }
        for c in &mut fresh {
            c.ghosts.shrink_to_fit();
            c.nodes.shrink_to_fit();
            c.range.shrink_to_fit();
            c.used.shrink_to_fit();
            c.keys.shrink_to_fit();
        }
        self.classes = fresh;
    }

    /// The ghost in slot `s` of block `b`.
    #[inline(always)]
    pub(crate) fn ghost(&self, b: Block, s: u32) -> Ghost {
        self.classes[b.class as usize].ghosts[b.index as usize * (b.p() + 2) + s as usize]
    }

    /// The ghosts of block `b`'s occupied slots.
    pub(crate) fn members(&self, b: Block) -> impl Iterator<Item = Ghost> + '_ {
        let p = b.p();
        let i = b.index as usize;
        let c = &self.classes[b.class as usize];
        let uw = p.div_ceil(64);
        let used = &c.used[i * uw..(i + 1) * uw];
        let ghosts = &c.ghosts[i * (p + 2)..(i + 1) * (p + 2)];
        used.iter().enumerate().flat_map(move |(w, &bits)| {
            let mut b = bits;
            std::iter::from_fn(move || {
                if b == 0 {
                    return None;
                }
                let k = b.trailing_zeros() as usize;
                b &= b - 1;
                Some(ghosts[w * 64 + k])
            })
        })
    }

    /// Bytes held (by capacity), free blocks included.
    pub(crate) fn bytes(&self) -> usize {
        self.classes
            .iter()
            .map(|c| {
                c.ghosts.capacity() * size_of::<Ghost>()
                    + c.nodes.capacity() * size_of::<Node>()
                    + c.range.capacity() * size_of::<Range>()
                    + (c.used.capacity() + c.keys.capacity()) * 8
                    + c.free.capacity() * 4
            })
            .sum::<usize>()
            + self.classes.capacity() * size_of::<Class>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_are_recycled_and_cleared() {
        let mut a = Arena::new();
        assert_eq!(Arena::class_for(1), 0);
        assert_eq!(Arena::class_for(2), 2);
        assert_eq!(Arena::class_for(10), 4);
        let b = a.alloc(3);
        let g = Ghost {
            x: 1.0,
            u: 0.5,
            t: 0.0,
            key: 7,
        };
        a.envelope(b).set(2, Some(g), 0.0);
        assert_eq!(a.root(b).top, 2);
        assert_eq!(a.members(b).collect::<Vec<_>>(), vec![g]);
        a.release(b);
        let bytes = a.bytes();
        let c = a.alloc(3);
        assert_eq!(c, b);
        assert_eq!(a.bytes(), bytes);
        assert_eq!(a.members(c).count(), 0);
        assert_eq!(a.root(c).top, 8);
        assert_eq!(a.range(c), Range::EMPTY);
    }

    /// A grown block holds the same ghosts at doubled slots, with the same root, and
    /// takes new ghosts: copied from a tree, built from a small block's scanned root
    /// (the tree's validities are bounds, no later than the scan's exact ones).
    #[test]
    fn grow_copies_the_tree() {
        for class in [3u8, 4] {
            let mut a = Arena::new();
            let b = a.alloc(class);
            let mut env = a.envelope(b);
            for (s, (x, u)) in [(0.0, 1.0), (1.0, 0.5), (2.0, -0.5), (2.5, -1.0), (0.5, 2.0)]
                .into_iter()
                .enumerate()
            {
                env.place(
                    s,
                    Ghost {
                        x,
                        u,
                        t: 0.0,
                        key: s as i64,
                    },
                );
            }
            env.build(0.0);
            let root = a.root(b);
            let range = a.range(b);
            let g = a.grow(b, 0.0);
            assert_eq!(g.class, class + 1);
            let r = a.root(g);
            assert_eq!((r.top, r.bot), (2 * root.top, 2 * root.bot));
            if b.p() > SCAN_SLOTS {
                assert_eq!((r.tv, r.bv), (root.tv, root.bv));
            } else {
                assert!(r.tv <= root.tv && r.bv <= root.bv, "{r:?} vs {root:?}");
            }
            assert_eq!(a.range(g), range);
            assert_eq!(a.members(g).count(), 5);
            let mut env = a.envelope(g);
            env.set(
                3,
                Some(Ghost {
                    x: 9.0,
                    u: 0.0,
                    t: 0.0,
                    key: 9,
                }),
                0.0,
            );
            assert_eq!(a.root(g).top, 3);
        }
    }
}
