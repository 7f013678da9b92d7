//! Free slots of a block: the empty slot nearest to a place, by the occupancy bits.

/// The index of the zero bit nearest to `at` among the first `p` bits of `words`
/// (ties to the upper one if `up`, else to the lower one), or `None`.
pub(crate) fn nearest_zero(words: &[u64], p: usize, at: usize, up: bool) -> Option<usize> {
    let valid = |w: usize| -> u64 {
        let bits = p.saturating_sub(w * 64).min(64);
        if bits == 64 {
            u64::MAX
        } else {
            (1u64 << bits) - 1
        }
    };
    let free = |w: usize| !words[w] & valid(w);
    let (w0, b0) = (at / 64, at % 64);
    let f = free(w0);
    if f != 0 {
        let below = f & ((1u64 << b0) | ((1u64 << b0) - 1));
        let above = f & !((1u64 << b0) - 1);
        let lo = (below != 0).then(|| 63 - below.leading_zeros() as usize);
        let hi = (above != 0).then(|| above.trailing_zeros() as usize);
        let pick = match (lo, hi) {
            (Some(l), Some(h)) => {
                let (dl, dh) = (b0 - l, h - b0);
                if dl < dh || (dl == dh && !up) { l } else { h }
            }
            (Some(l), None) => l,
            (None, Some(h)) => h,
            (None, None) => unreachable!("f != 0"),
        };
        return Some(w0 * 64 + pick);
    }
    let n = words.len();
    for d in 1..n {
        let below = (w0 >= d).then(|| free(w0 - d)).filter(|&f| f != 0);
        let above = (w0 + d < n).then(|| free(w0 + d)).filter(|&f| f != 0);
        let lo = below.map(|f| (w0 - d) * 64 + 63 - f.leading_zeros() as usize);
        let hi = above.map(|f| (w0 + d) * 64 + f.trailing_zeros() as usize);
        match (lo, hi) {
            (Some(l), Some(h)) => {
                let (dl, dh) = (at - l, h - at);
                return Some(if dl < dh || (dl == dh && !up) { l } else { h });
            }
            (Some(x), None) | (None, Some(x)) => return Some(x),
            (None, None) => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_free_slot() {
        let mut words = vec![u64::MAX, u64::MAX];
        assert_eq!(nearest_zero(&words, 128, 5, false), None);
        words[1] &= !(1 << 7);
        assert_eq!(nearest_zero(&words, 128, 5, false), Some(64 + 7));
        words[0] &= !(1 << 2);
        assert_eq!(nearest_zero(&words, 128, 5, false), Some(2));
        words[0] &= !(1 << 7);
        assert_eq!(nearest_zero(&words, 128, 5, false), Some(7));
        assert_eq!(nearest_zero(&words, 128, 4, false), Some(2));
        // bits past p do not count
        let words = vec![0b0111u64];
        assert_eq!(nearest_zero(&words, 3, 0, false), None);
        assert_eq!(nearest_zero(&words, 4, 0, false), Some(3));
    }
}
