//! Merging two neighbouring trains whose velocities fit one window: by inserting the
//! smaller train's ghosts into the larger one's tree, or by rebuilding both as one.

use super::GhostEngine;
use super::arena::{Arena, key_words};
use super::crossings;
use super::envelope::Ghost;
use crate::restitution::Restitution;

/// Two sequences in (near) velocity order merged into one.
fn merge_by_velocity(a: &[Ghost], b: &[Ghost]) -> Vec<Ghost> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if b[j].u < a[i].u {
            out.push(b[j]);
            j += 1;
        } else {
            out.push(a[i]);
            i += 1;
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

impl<R: Restitution> GhostEngine<R> {
    /// Merges train `b = next(a)` into `a` if they are different, do not meet across the
    /// wrap-around point and their velocities fit in one window. Returns whether it did.
    pub(super) fn try_merge(&mut self, a: u32) -> bool {
        let b = self.trains[a as usize].next;
        if b == a || b == self.first {
            return false;
        }
        let (ra, rb) = (self.trains[a as usize], self.trains[b as usize]);
        let (ga, gb) = (self.arena.range(ra.block), self.arena.range(rb.block));
        if ga.hi.max(gb.hi) - ga.lo.min(gb.lo) > self.w {
            return false;
        }
        let (ma, mb) = (ra.len as usize, rb.len as usize);
        debug_assert_eq!(self.arena.members(ra.block).count(), ma, "train {a}");
        debug_assert_eq!(self.arena.members(rb.block).count(), mb, "train {b}");
        let (big, small) = if ma >= mb { (ra, rb) } else { (rb, ra) };
        let room = big.block.p() - big.len as usize;
        let levels = big.block.class as usize + 1;
        if small.len as usize <= room && small.len as usize * levels <= 2 * (ma + mb) {
            self.merge_inserting(a, b, ma >= mb);
            self.stats.merges_inserted += 1;
        } else {
            // Both rebuilt: `b`'s keys go above `a`'s, the two slot orders merged by
            // velocity.
            let kbits = 64 * key_words(1 << Arena::class_for(ma + mb)) as i64;
            let span = (ra.kmax - ra.kmin + 1) + (rb.kmax - rb.kmin + 1);
            let (shift_a, shift_b) = if span <= kbits {
                let base = (kbits - span) / 2;
                (base - ra.kmin, base + (ra.kmax - ra.kmin + 1) - rb.kmin)
            } else {
                (0, ra.kmax + 1 - rb.kmin)
            };
            let mut left: Vec<Ghost> = std::mem::take(&mut self.scratch);
            left.clear();
            left.extend(self.arena.members(ra.block).map(|g| Ghost {
                key: g.key + shift_a,
                ..g
            }));
            let right: Vec<Ghost> = self
                .arena
                .members(rb.block)
                .map(|g| Ghost {
                    key: g.key + shift_b,
                    ..g
                })
                .collect();
            self.scratch = merge_by_velocity(&left, &right);
            if span > kbits {
                self.renumber_scratch();
            }
            self.restore(a, ma + mb);
            self.arena.release(rb.block);
            self.stats.merges_rebuilt += 1;
        }
        let after = rb.next;
        let r = &mut self.trains[a as usize];
        r.next = after;
        r.len = (ma + mb) as u32;
        self.trains[after as usize].prev = a;
        self.trains[b as usize].live = false;
        self.free_trains.push(b);
        self.queue.set(b, f64::INFINITY);
        #[cfg(debug_assertions)]
        self.check_train(a, "merge");
        true
    }

    /// Renumbers the keys of the ghosts in `self.scratch` to `0..` (keeping their
    /// order), for a block whose bitset is then recentred by [`Self::restore`].
    fn renumber_scratch(&mut self) {
        let mut order: Vec<usize> = (0..self.scratch.len()).collect();
        order.sort_unstable_by_key(|&i| self.scratch[i].key);
        let p = Arena::class_for(self.scratch.len());
        let kbits = 64 * key_words(1 << p) as i64;
        let base = (kbits - self.scratch.len() as i64) / 2;
        for (k, &i) in order.iter().enumerate() {
            self.scratch[i].key = base + k as i64;
        }
    }

    /// Merges `b = next(a)` into `a` by inserting the smaller train's ghosts (in key
    /// order, keyed beyond the larger train's end that faces it) into the larger one's
    /// tree; `a_is_big` says which is the larger. `a` ends up with the larger's block.
    fn merge_inserting(&mut self, a: u32, b: u32, a_is_big: bool) {
        let (big, small) = if a_is_big { (a, b) } else { (b, a) };
        let sb = self.trains[small as usize].block;
        self.scratch.clear();
        self.scratch.extend(self.arena.members(sb));
        self.scratch.sort_unstable_by_key(|g| g.key);
        let moved = std::mem::take(&mut self.scratch);
        // The small train is `b` (above `a`): its ghosts join at the top in key order;
        // or it is `a` (below `b`): they join at the bottom, highest key first.
        if a_is_big {
            for g in &moved {
                let key = self.next_key(big, true);
                self.insert(big, Ghost { key, ..*g });
            }
        } else {
            for g in moved.iter().rev() {
                let key = self.next_key(big, false);
                self.insert(big, Ghost { key, ..*g });
            }
        }
        self.scratch = moved;
        self.arena.release(sb);
        if !a_is_big {
            let rb = self.trains[b as usize];
            let r = &mut self.trains[a as usize];
            r.block = rb.block;
            r.kmin = rb.kmin;
            r.kmax = rb.kmax;
        }
    }

    /// Moves train `x` to a new block holding the ghosts in `self.scratch` (keys as
    /// they are), sized for `m` of them, and gives the old block back.
    /// The ghosts are taken in the order they are in: in velocity order, or nearly
    /// (slot order, which is velocity order up to the joins that found no free slot at
    /// their place), which only changes how often certificates fail.
    fn restore(&mut self, x: u32, m: usize) {
        let train = self.trains[x as usize];
        let block = self.arena.alloc(Arena::class_for(m));
        let p = block.p();
        let (mut env, keys) = self.arena.parts(block);
        let mut kmin = i64::MAX;
        let mut kmax = i64::MIN;
        for (i, g) in self.scratch.iter().enumerate() {
            env.place(i * p / m, *g);
            crossings::insert(keys, g.key);
            kmin = kmin.min(g.key);
            kmax = kmax.max(g.key);
        }
        env.build(self.now);
        self.arena.release(train.block);
        let r = &mut self.trains[x as usize];
        r.block = block;
        r.len = m as u32;
        r.kmin = kmin;
        r.kmax = kmax;
    }
}
