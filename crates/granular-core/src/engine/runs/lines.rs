//! A run's ghost lines: their envelopes (the run's outermost particles over time) and
//! the crossings between them (see the module docs of [`super`]).

/// A free particle of a run: position `x` at time `t`, velocity `u`, and the key that
/// orders it against the run's other members as they stood when it joined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Ghost {
    pub(super) x: f64,
    pub(super) u: f64,
    pub(super) t: f64,
    pub(super) key: i64,
}

impl Ghost {
    #[inline(always)]
    pub(super) fn at(&self, s: f64) -> f64 {
        self.x + self.u * (s - self.t)
    }
}

/// One linear piece of an envelope: from time `from` on, ghost `g` is the extreme one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Piece {
    pub(super) from: f64,
    pub(super) g: Ghost,
}

pub(super) fn velocity_range(ghosts: &[Ghost]) -> (f64, f64) {
    ghosts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), g| {
            (lo.min(g.u), hi.max(g.u))
        })
}

/// Of two ghosts on the same line, whether `g` is the outer one (the upper envelope's
/// for `sign = 1`): the real order of coincident ghosts is their key order.
#[inline]
pub(super) fn outer(g: &Ghost, other: &Ghost, sign: f64) -> bool {
    if sign > 0.0 {
        g.key > other.key
    } else {
        g.key < other.key
    }
}

/// The envelope of `ghosts` from time `t0` on: the upper one (`sign = 1`) or the lower
/// one (`sign = -1`). Starts with ghost `start` if given (the one known to be extreme),
/// else with the extreme ghost at `t0` (ties to the one moving outwards faster, then to
/// the outer one in key order), and follows it until a ghost moving outwards faster
/// overtakes it. The overtaking times are compared as fractions, without divisions.
pub(super) fn envelope(
    ghosts: &[Ghost],
    t0: f64,
    sign: f64,
    fastest: f64,
    start: Option<usize>,
    out: &mut Vec<Piece>,
) {
    out.clear();
    let mut cur = match start {
        Some(i) => i,
        None => {
            let mut cur = 0usize;
            let mut best_p = sign * ghosts[0].at(t0);
            for (i, g) in ghosts.iter().enumerate().skip(1) {
                let p = sign * g.at(t0);
                let c = &ghosts[cur];
                if p > best_p
                    || (p == best_p
                        && (sign * g.u > sign * c.u || (g.u == c.u && outer(g, c, sign))))
                {
                    cur = i;
                    best_p = p;
                }
            }
            cur
        }
    };
    let mut from = t0;
    loop {
        let c = ghosts[cur];
        out.push(Piece { from, g: c });
        let pc = sign * c.at(from);
        let uc = sign * c.u;
        if uc >= fastest {
            break;
        }
        // The earliest overtaker: the smallest `num / du` (`du > 0`), kept as a fraction.
        let (mut bn, mut bd) = (0.0f64, 0.0f64);
        let mut next = usize::MAX;
        for (j, g) in ghosts.iter().enumerate() {
            let du = sign * g.u - uc;
            if du > 0.0 {
                let num = (pc - sign * g.at(from)).max(0.0);
                let (l, r) = (num * bd, bn * du);
                let better = next == usize::MAX
                    || l < r
                    || (l == r
                        && (sign * g.u > sign * ghosts[next].u
                            || (g.u == ghosts[next].u && outer(g, &ghosts[next], sign))));
                if better {
                    bn = num;
                    bd = du;
                    next = j;
                }
            }
        }
        if next == usize::MAX {
            break;
        }
        from += bn / bd;
        cur = next;
    }
}

/// The envelope of the union of two runs from time `t0` on, from their envelopes `p`
/// and `q` (upper for `sign = 1`, lower for `-1`): the outer of the two current pieces,
/// switching where the inner one overtakes it. `O(len p + len q)`, no scan of ghosts.
pub(super) fn combine(p: &[Piece], q: &[Piece], t0: f64, sign: f64, out: &mut Vec<Piece>) {
    fn push(out: &mut Vec<Piece>, from: f64, g: Ghost) {
        if out.last().is_none_or(|l| l.g != g) {
            out.push(Piece { from, g });
        }
    }
    out.clear();
    for (s, end, a, b) in stretches(p, q, t0) {
        let (ya, yb) = (sign * a.at(s), sign * b.at(s));
        let a_out = ya > yb
            || (ya == yb && (sign * a.u > sign * b.u || (a.u == b.u && outer(&a, &b, sign))));
        let (o, inner) = if a_out { (a, b) } else { (b, a) };
        push(out, s, o);
        let du = sign * (inner.u - o.u);
        if du > 0.0 {
            let t = s + (sign * o.at(s) - sign * inner.at(s)).max(0.0) / du;
            if t < end {
                push(out, t, inner);
            }
        }
    }
}

/// The stretches of time from `t0` on over which neither of two envelopes changes
/// piece, in order: `(start, end, p's ghost, q's ghost)`; the last ends at `+inf`.
pub(super) fn stretches<'a>(
    p: &'a [Piece],
    q: &'a [Piece],
    t0: f64,
) -> impl Iterator<Item = (f64, f64, Ghost, Ghost)> + 'a {
    let (mut i, mut j, mut s) = (piece_at(p, t0), piece_at(q, t0), t0);
    let mut done = false;
    std::iter::from_fn(move || {
        if done {
            return None;
        }
        let na = p.get(i + 1).map_or(f64::INFINITY, |x| x.from);
        let nb = q.get(j + 1).map_or(f64::INFINITY, |x| x.from);
        let end = na.min(nb);
        let item = (s, end, p[i].g, q[j].g);
        if end == f64::INFINITY {
            done = true;
        } else {
            i += usize::from(na == end);
            j += usize::from(nb == end);
            s = end;
        }
        Some(item)
    })
}

/// Whether ghost `a`, below `b` in key order, has overtaken it by time `now` (`pa`,
/// `pb` their positions then): it must be ahead or level now, faster, and faster by at most the
/// window `w`. Two ghosts on one line (particles that stuck together) thus never cross,
/// rounding cannot make a slower ghost pass a faster one, and a ghost that has just
/// joined with a velocity outside the window keeps its place: meeting its neighbour is
/// an inelastic collision, an event, not a crossing. An approaching pair inside the
/// window that is level (a collision exactly at `now`, which the other engines execute
/// at `now`) or ahead only by rounding is counted as crossed: inside a run it meets at
/// once, elastically.
#[inline]
pub(super) fn overtook(a: &Ghost, pa: f64, b: &Ghost, pb: f64, w: f64) -> bool {
    a.u > b.u && a.u - b.u <= w && pa >= pb
}

/// Puts `ghosts` (in key order, with `pos` their positions at `now`) into their real
/// order at `now` by insertion sort on [`overtook`] and returns the number of swaps,
/// which is the number of crossings since the keys were set. `O(m + crossings)`.
pub(super) fn real_order(ghosts: &mut [Ghost], pos: &mut [f64], w: f64) -> u64 {
    let mut crossed = 0;
    for i in 1..ghosts.len() {
        let mut j = i;
        while j > 0 && overtook(&ghosts[j - 1], pos[j - 1], &ghosts[j], pos[j], w) {
            ghosts.swap(j - 1, j);
            pos.swap(j - 1, j);
            j -= 1;
            crossed += 1;
        }
    }
    crossed
}

/// Index of the piece of `pieces` in force at time `t`.
#[inline]
pub(super) fn piece_at(pieces: &[Piece], t: f64) -> usize {
    let mut i = 0;
    while i + 1 < pieces.len() && pieces[i + 1].from <= t {
        i += 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelope_follows_the_extreme_ghost() {
        let g = |x: f64, u: f64, key: i64| Ghost { x, u, t: 0.0, key };
        let ghosts = [
            g(0.0, 0.0, 0),
            g(-1.0, 1.0, 1),
            g(-3.0, 2.0, 2),
            g(-0.5, -1.0, 3),
        ];
        let mut up = Vec::new();
        envelope(&ghosts, 0.0, 1.0, 2.0, None, &mut up);
        // 0 until t = 1 (1 overtakes), then 1 until t = 2 (2 overtakes), then 2.
        assert_eq!(
            up.iter().map(|p| p.g.key).collect::<Vec<_>>(),
            vec![0, 1, 2]
        );
        assert_eq!(up[1].from, 1.0);
        assert_eq!(up[2].from, 2.0);
        let mut down = Vec::new();
        envelope(&ghosts, 0.0, -1.0, 1.0, None, &mut down);
        assert_eq!(down[0].g.key, 2);
        // brute force: at many times the envelope's ghost is the extreme one
        for s in 0..50 {
            let t = f64::from(s) * 0.1;
            let top = up[piece_at(&up, t)].g;
            let bottom = down[piece_at(&down, t)].g;
            let max = ghosts
                .iter()
                .map(|g| g.at(t))
                .fold(f64::NEG_INFINITY, f64::max);
            let min = ghosts.iter().map(|g| g.at(t)).fold(f64::INFINITY, f64::min);
            assert!((top.at(t) - max).abs() < 1e-12, "t = {t}");
            assert!((bottom.at(t) - min).abs() < 1e-12, "t = {t}");
        }
    }

    #[test]
    fn coincident_ghosts_keep_their_key_order() {
        let g = |x: f64, u: f64, key: i64| Ghost { x, u, t: 0.0, key };
        // Two particles stuck together (same line) never cross; a slower ghost never
        // passes a faster one, whatever rounding says; a pair faster by more than the
        // window has not crossed inside a run; a level pair closing in meets now.
        let mut ghosts = [g(1.0, 0.5, 0), g(1.0, 0.5, 1)];
        let mut pos = [1.0 + 1e-16, 1.0];
        assert_eq!(real_order(&mut ghosts, &mut pos, 1.0), 0);
        let mut ghosts = [g(1.0, 0.5, 0), g(1.0, 0.1, 1)];
        let mut pos = [1.0, 1.0];
        assert_eq!(real_order(&mut ghosts, &mut pos, 1.0), 1);
        let mut ghosts = [g(1.0, 0.2, 0), g(1.0, 0.3, 1)];
        let mut pos = [1.0 + 1e-15, 1.0];
        assert_eq!(real_order(&mut ghosts, &mut pos, 1.0), 0);
        let mut ghosts = [g(1.0, 2.0, 0), g(1.0, 0.0, 1)];
        let mut pos = [1.1, 1.0];
        assert_eq!(real_order(&mut ghosts, &mut pos, 1.0), 0);
        assert_eq!(real_order(&mut ghosts, &mut pos, 3.0), 1);
        assert_eq!(ghosts[0].key, 1);
    }
}
