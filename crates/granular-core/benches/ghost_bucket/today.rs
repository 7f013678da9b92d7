//! The baseline: today's envelope and arena, compiled from the ghost engine's own source
//! files, driven through the same operations as the prototype.
//!
//! The operations are the engine's (`engine::ghost::events`): a leaf-to-root path is
//! `Envelope::set` on the train's top slot (the departure and the arrival of one ghost in
//! one climb, velocity ranges included); a move across a boundary is `leave` (vacate the
//! slot), `insert_beside` (the free slot nearest the passed ghost, or a larger block when
//! full) and the vacated slot's `refill`, then the two trains' faces read for the
//! predictions. The key bitsets and crossing counts are left out on both sides: the
//! prototype does not change them.

#[allow(dead_code, unused_imports)]
#[path = "../../src/engine/ghost/free_slots.rs"]
mod free_slots;

#[allow(dead_code, unused_imports)]
#[path = "../../src/engine/ghost/envelope.rs"]
mod envelope;

#[allow(dead_code, unused_imports)]
#[path = "../../src/engine/ghost/arena.rs"]
mod arena;

use crate::bucket::Line;
use arena::{Arena, Block};
use envelope::Ghost;

/// A train of the baseline: its block and the bounds of its keys.
#[derive(Debug, Clone, Copy)]
struct Train {
    block: Block,
    kmin: i64,
}

/// Every train in one arena, as the ghost engine keeps them.
#[derive(Debug, Clone)]
pub struct Today {
    arena: Arena,
    trains: Vec<Train>,
}

fn ghost(g: Line) -> Ghost {
    Ghost {
        x: g.x,
        u: g.u,
        t: g.t,
        key: g.key,
    }
}

fn line(g: Ghost) -> Line {
    Line {
        x: g.x,
        u: g.u,
        t: g.t,
        key: g.key,
    }
}

impl Today {
    pub fn new() -> Today {
        Today {
            arena: Arena::new(),
            trains: Vec::new(),
        }
    }

    /// Adds a train of `lines` at `now` as `GhostEngine::store` does: a block of
    /// `Arena::class_for(m)`, the lines in velocity order spread over the slots.
    pub fn add_train(&mut self, lines: &[Line], now: f64) -> usize {
        let block = self.arena.alloc(Arena::class_for(lines.len()));
        let p = block.p();
        let mut sorted: Vec<Ghost> = lines.iter().map(|&g| ghost(g)).collect();
        sorted.sort_unstable_by(|a, b| a.u.total_cmp(&b.u).then(a.key.cmp(&b.key)));
        let m = sorted.len();
        let (mut env, _) = self.arena.parts(block);
        for (i, g) in sorted.iter().enumerate() {
            env.place(i * p / m, *g);
        }
        env.build(now);
        let kmin = lines.iter().map(|g| g.key).min().unwrap_or(0);
        self.trains.push(Train { block, kmin });
        self.trains.len() - 1
    }

    /// Levels of train `r`'s tree (0 for a scanned block, which has none).
    pub fn levels(&self, r: usize) -> u32 {
        let p = self.trains[r].block.p();
        if p <= envelope::SCAN_SLOTS {
            0
        } else {
            p.trailing_zeros()
        }
    }

    /// The train's top and bottom lines and their validities.
    #[inline(always)]
    pub fn root(&self, r: usize) -> (Line, f64, Line, f64) {
        let b = self.trains[r].block;
        let n = self.arena.root(b);
        (
            line(self.arena.ghost(b, n.top)),
            n.tv,
            line(self.arena.ghost(b, n.bot)),
            n.bv,
        )
    }

    /// The top ghost of train `r` rewritten into its slot: one leaf-to-root path.
    #[inline(always)]
    pub fn path(&mut self, r: usize, now: f64) -> u32 {
        let b = self.trains[r].block;
        let s = self.arena.root(b).top;
        let g = self.arena.ghost(b, s);
        self.arena.envelope(b).set(s as usize, Some(g), now)
    }

    /// Train `a`'s top moves into `b = next(a)`, level with `b`'s bottom, as
    /// `GhostEngine::move_across` does with `down`; returns its slot in `b` and its line
    /// before the move.
    #[inline(always)]
    pub fn move_down(&mut self, a: usize, b: usize, now: f64) -> (u32, Line) {
        let (ba, bb) = (self.trains[a].block, self.trains[b].block);
        let sa = self.arena.root(ba).top;
        let moved = self.arena.ghost(ba, sa);
        let fits = self.arena.range(bb).span_with(moved.u);
        self.arena.envelope(ba).vacate(sa as usize);
        let sb = self.arena.root(bb).bot;
        let passed = self.arena.ghost(bb, sb);
        let g = Ghost {
            x: passed.at(now),
            t: now,
            key: self.trains[b].kmin - 1,
            ..moved
        };
        let slot = self.insert_beside(b, g, sb as usize, true, now);
        self.arena.envelope(ba).refill(sa as usize, None, now);
        std::hint::black_box((fits, self.root(a), self.root(b)));
        (slot, line(moved))
    }

    /// The ghost in `slot` of train `b` moves back into `a = prev(b)` as `g`, beside
    /// `a`'s top (the move upwards of `move_across`).
    #[inline(always)]
    pub fn move_up(&mut self, a: usize, b: usize, slot: u32, g: Line, now: f64) {
        let (ba, bb) = (self.trains[a].block, self.trains[b].block);
        let fits = self.arena.range(ba).span_with(g.u);
        self.arena.envelope(bb).vacate(slot as usize);
        let sa = self.arena.root(ba).top;
        self.insert_beside(a, ghost(g), sa as usize, false, now);
        self.arena.envelope(bb).refill(slot as usize, None, now);
        std::hint::black_box((fits, self.root(a), self.root(b)));
    }

    /// `GhostEngine::insert_beside` (and its fallback `insert`) without the key bitset.
    #[inline(always)]
    fn insert_beside(&mut self, x: usize, g: Ghost, s: usize, up: bool, now: f64) -> u32 {
        let block = self.trains[x].block;
        let mut env = self.arena.envelope(block);
        if let Some(slot) = env.slot_beside(s, up) {
            env.set(slot, Some(g), now);
            return slot as u32;
        }
        if let Some(slot) = env.slot_near(g.u) {
            env.set(slot, Some(g), now);
            return slot as u32;
        }
        let block = self.arena.grow(block, now);
        self.trains[x].block = block;
        let mut env = self.arena.envelope(block);
        let slot = env.slot_near(g.u).unwrap_or(1);
        env.set(slot, Some(g), now);
        slot as u32
    }

    /// The lines of train `r` (for the checks).
    pub fn members(&self, r: usize) -> Vec<Line> {
        self.arena.members(self.trains[r].block).map(line).collect()
    }

    /// Bytes held by the arena.
    pub fn bytes(&self) -> usize {
        self.arena.bytes()
    }
}
