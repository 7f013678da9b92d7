//! Counting the collisions inside trains without executing them.
//!
//! Two members of a train are straight lines while both are members, so they cross at
//! most once, and every crossing is one elastic collision of the real gas. Each member
//! carries a key that orders it against the other members as they stood when it joined:
//! a ghost joining at the top gets a key above every other, one joining at the bottom a
//! key below, and when two trains merge the right one's members are keyed above the left
//! one's (the trains met at their boundary, so every left member was behind every right
//! one). Keys are bit positions in a per-train bitset.
//!
//! - **A ghost leaving at the top** (the train's rightmost particle collides with the
//!   next train) has passed exactly the members that were above it in key order: a
//!   member above it that it had not passed would still be ahead of it. So its
//!   crossings are a rank query, the number of set bits above its key
//!   ([`count_between`]); at the bottom, the set bits below.
//! - **At an observation time** the remaining crossings are the inversions between key
//!   order and real order, counted by a merge sort ([`real_order`]) in `O(m log m)`,
//!   whatever their number. The order of a pair is [`overtook`]: the faster of two
//!   members has passed the slower one only if it is ahead or level *and* their
//!   velocities differ by at most the window, so two ghosts on one line (particles stuck
//!   together) keep their key order whatever the rounding, and a level pair that is
//!   closing counts as crossed (a collision exactly at the observation time counts then,
//!   as in the other engines).
//!
//! In exact arithmetic both counts are exact. In floating point they follow the
//! engine's computed positions; only ghosts within rounding of each other (three or more
//! at one point at one instant, as in the simultaneous contacts of particles stuck with
//! `r0 = 0`) can be ordered differently from another engine's.

use super::envelope::Ghost;

/// Sets bit `k`.
#[inline]
pub(crate) fn insert(words: &mut [u64], k: i64) {
    let k = k as usize;
    words[k / 64] |= 1 << (k % 64);
}

/// Clears bit `k`.
#[inline]
pub(crate) fn remove(words: &mut [u64], k: i64) {
    let k = k as usize;
    words[k / 64] &= !(1 << (k % 64));
}

/// The number of set bits at positions `lo..=hi` (0 if `hi < lo`).
#[inline]
pub(crate) fn count_between(words: &[u64], lo: i64, hi: i64) -> u64 {
    if hi < lo {
        return 0;
    }
    let (lo, hi) = (lo as usize, hi as usize);
    let (wl, wh) = (lo / 64, hi / 64);
    let low_mask = !0u64 << (lo % 64);
    let high_mask = !0u64 >> (63 - hi % 64);
    if wl == wh {
        return u64::from((words[wl] & low_mask & high_mask).count_ones());
    }
    let mut n = (words[wl] & low_mask).count_ones() + (words[wh] & high_mask).count_ones();
    for w in &words[wl + 1..wh] {
        n += w.count_ones();
    }
    u64::from(n)
}

/// The members above key `k` among the `m - 1` others of a train whose keys lie in
/// `kmin..=kmax`, counting whichever side of `k` is shorter.
#[inline]
pub(crate) fn count_above(words: &[u64], k: i64, kmin: i64, kmax: i64, m: u64) -> u64 {
    if kmax - k <= k - kmin {
        count_between(words, k + 1, kmax)
    } else {
        (m - 1) - count_between(words, kmin, k - 1)
    }
}

/// The members below key `k` (see [`count_above`]).
#[inline]
pub(crate) fn count_below(words: &[u64], k: i64, kmin: i64, kmax: i64, m: u64) -> u64 {
    (m - 1) - count_above(words, k, kmin, kmax, m)
}

/// Whether ghost `a`, below `b` in key order, has passed it by the time their
/// positions are `pa` and `pb`: it must be faster by at most the window `w`, and ahead
/// or level.
#[inline]
pub(crate) fn overtook(a: &Ghost, pa: f64, b: &Ghost, pb: f64, w: f64) -> bool {
    a.u > b.u && a.u - b.u <= w && pa >= pb
}

/// Puts `members` (each `(position now, ghost)`, given in key order) into their real
/// order by a merge sort on [`overtook`] and returns the number of inversions, i.e. the
/// crossings since the keys were set. `buf` is scratch space.
pub(crate) fn real_order(members: &mut [(f64, Ghost)], w: f64, buf: &mut Vec<(f64, Ghost)>) -> u64 {
    let n = members.len();
    if n < 2 {
        return 0;
    }
    if n <= 16 {
        // insertion sort: the same order for short trains, without the merging overhead
        let mut crossed = 0;
        for i in 1..n {
            let mut j = i;
            while j > 0 {
                let (l, r) = (&members[j - 1], &members[j]);
                if !overtook(&l.1, l.0, &r.1, r.0, w) {
                    break;
                }
                members.swap(j - 1, j);
                crossed += 1;
                j -= 1;
            }
        }
        return crossed;
    }
    let (left, right) = members.split_at_mut(n / 2);
    let mut crossed = real_order(left, w, buf) + real_order(right, w, buf);
    buf.clear();
    let (mut i, mut j) = (0, 0);
    while i < left.len() && j < right.len() {
        let (l, r) = (&left[i], &right[j]);
        if overtook(&l.1, l.0, &r.1, r.0, w) {
            buf.push(*r);
            crossed += (left.len() - i) as u64;
            j += 1;
        } else {
            buf.push(*l);
            i += 1;
        }
    }
    buf.extend_from_slice(&left[i..]);
    buf.extend_from_slice(&right[j..]);
    members.copy_from_slice(buf);
    crossed
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn bit_counts() {
        let mut w = vec![0u64; 4];
        for k in [0, 3, 63, 64, 100, 200, 255] {
            insert(&mut w, k);
        }
        assert_eq!(count_between(&w, 0, 255), 7);
        assert_eq!(count_between(&w, 1, 63), 2);
        assert_eq!(count_between(&w, 64, 64), 1);
        assert_eq!(count_between(&w, 65, 199), 1);
        assert_eq!(count_between(&w, 5, 4), 0);
        remove(&mut w, 100);
        assert_eq!(count_between(&w, 65, 255), 2);
        // above / below a member, from either side
        assert_eq!(count_above(&w, 3, 0, 255, 6), 4);
        assert_eq!(count_below(&w, 3, 0, 255, 6), 1);
        assert_eq!(count_above(&w, 200, 0, 255, 6), 1);
        assert_eq!(count_below(&w, 200, 0, 255, 6), 4);
    }

    /// On distinct positions and velocities within the window, the merge sort sorts by
    /// position and counts the inversions a brute-force double loop counts.
    #[test]
    fn merge_sort_counts_inversions() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let mut buf = Vec::new();
        for n in [0usize, 1, 2, 5, 16, 17, 40, 300] {
            let mut m: Vec<(f64, Ghost)> = (0..n)
                .map(|k| {
                    let u = rng.random_range(-1.0..1.0);
                    let x: f64 = rng.random_range(0.0..10.0);
                    (
                        x,
                        Ghost {
                            x,
                            u,
                            t: 0.0,
                            key: k as i64,
                        },
                    )
                })
                .collect();
            // consistent with velocities: a later key that is behind is slower
            m.sort_by(|a, b| a.0.total_cmp(&b.0));
            for (k, e) in m.iter_mut().enumerate() {
                e.1.key = k as i64;
            }
            // move them on: now the order at s = 1.5
            let s = 1.5;
            for e in m.iter_mut() {
                e.0 = e.1.at(s);
            }
            let mut brute = 0;
            for i in 0..n {
                for j in i + 1..n {
                    brute += u64::from(m[i].0 > m[j].0);
                }
            }
            let got = real_order(&mut m, 3.0, &mut buf);
            assert_eq!(got, brute, "n = {n}");
            assert!(m.windows(2).all(|p| p[0].0 <= p[1].0));
        }
    }
}
