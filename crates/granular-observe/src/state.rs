//! The accumulator state of one case: block tallies plus the set of realizations done.
//!
//! It is what a run checkpoints, what shards carry to `merge`, and what the analysis
//! re-reads for jackknife replicas. [`CaseState::encode`] gives a self-checking byte
//! string: the magic `GRANACC\0`, a format version, the payload length, a CRC-32 of the
//! payload, then the payload (postcard). [`CaseState::decode`] rejects anything else
//! with a [`StateError`] that says what is wrong.
//!
//! Format 2 is the payload of the [`CaseState`] alone. Format 3 (a study whose
//! `[correlations]` lists several grids) appends the further grids' correlation tallies,
//! per block and observation time ([`crate::tally::TimeTally::correlation_grids`]); a
//! state without further grids is written as format 2, byte for byte as before, and
//! both formats read.

use crate::correlations::CorrelationTally;
use crate::tally::Tally;
use serde::{Deserialize, Serialize};

const MAGIC: &[u8; 8] = b"GRANACC\0";
/// Version 2 added the coarse-graining variants and the transitions of every interval;
/// a version 1 file (from an older build) is refused by name.
const FORMAT: u32 = 2;
/// Version 3: version 2 followed by the further correlation grids' tallies.
const FORMAT_GRIDS: u32 = 3;

/// The further grids' tallies of a state: per block, per observation time, per grid.
type GridTallies = Vec<Vec<Vec<CorrelationTally>>>;

/// A set of realization indices as sorted, disjoint half-open ranges.
///
/// ```
/// use granular_observe::state::RealizationSet;
/// let mut s = RealizationSet::default();
/// for r in [3, 1, 2, 7] { s.insert(r); }
/// assert_eq!(s.ranges(), &[(1, 4), (7, 8)]);
/// assert_eq!(s.len(), 4);
/// assert!(s.contains(2) && !s.contains(5));
/// ```
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RealizationSet {
    ranges: Vec<(u64, u64)>,
}

impl RealizationSet {
    /// The set `lo..hi`.
    #[must_use]
    pub fn range(lo: u64, hi: u64) -> Self {
        RealizationSet {
            ranges: if lo < hi { vec![(lo, hi)] } else { Vec::new() },
        }
    }

    /// The ranges, sorted and disjoint.
    #[must_use]
    pub fn ranges(&self) -> &[(u64, u64)] {
        &self.ranges
    }

    /// Number of realizations.
    #[must_use]
    pub fn len(&self) -> u64 {
        self.ranges.iter().map(|(a, b)| b - a).sum()
    }

    /// True when empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }

    /// Whether `r` is in the set.
    #[must_use]
    pub fn contains(&self, r: u64) -> bool {
        let i = self.ranges.partition_point(|&(_, b)| b <= r);
        self.ranges.get(i).is_some_and(|&(a, _)| a <= r)
    }

    /// Adds `r`; returns false if it was already there.
    pub fn insert(&mut self, r: u64) -> bool {
        if self.contains(r) {
            return false;
        }
        let i = self.ranges.partition_point(|&(a, _)| a < r);
        self.ranges.insert(i, (r, r + 1));
        // merge with neighbours
        if i + 1 < self.ranges.len() && self.ranges[i].1 == self.ranges[i + 1].0 {
            self.ranges[i].1 = self.ranges[i + 1].1;
            self.ranges.remove(i + 1);
        }
        if i > 0 && self.ranges[i - 1].1 == self.ranges[i].0 {
            self.ranges[i - 1].1 = self.ranges[i].1;
            self.ranges.remove(i);
        }
        true
    }

    /// The first realization in both sets, if any.
    #[must_use]
    pub fn first_common(&self, other: &RealizationSet) -> Option<u64> {
        let (mut i, mut j) = (0, 0);
        while i < self.ranges.len() && j < other.ranges.len() {
            let (a, b) = self.ranges[i];
            let (c, d) = other.ranges[j];
            let lo = a.max(c);
            if lo < b.min(d) {
                return Some(lo);
            }
            if b <= d { i += 1 } else { j += 1 }
        }
        None
    }

    /// Adds every element of `other`.
    pub fn extend(&mut self, other: &RealizationSet) {
        for &(a, b) in &other.ranges {
            for r in a..b {
                self.insert(r);
            }
        }
    }

    /// The elements of `lo..hi` not in the set.
    #[must_use]
    pub fn missing(&self, lo: u64, hi: u64) -> Vec<u64> {
        (lo..hi).filter(|&r| !self.contains(r)).collect()
    }
}

/// Accumulated state of one case.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CaseState {
    /// Identifies the study (a hash of the resolved configuration and program version);
    /// states of different studies never mix.
    pub fingerprint: String,
    /// Case name.
    pub case: String,
    /// Realizations included.
    pub done: RealizationSet,
    /// One tally per jackknife block; realization `r` goes to block `r % blocks.len()`.
    pub blocks: Vec<Tally>,
}

/// A state file that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StateError {
    /// Not an accumulator file.
    #[error("not a granular accumulator file (bad magic)")]
    Magic,
    /// Written by an incompatible version.
    #[error(
        "accumulator format version {0} is not supported (this program reads versions 2 and 3; version 1 is from an older build: its tables/*.csv still read)"
    )]
    Version(u32),
    /// Shorter than its header says.
    #[error("accumulator file is truncated ({found} of {expected} bytes)")]
    Truncated {
        /// Bytes present.
        found: usize,
        /// Bytes expected.
        expected: usize,
    },
    /// Checksum mismatch.
    #[error("accumulator file is corrupt (checksum mismatch)")]
    Checksum,
    /// Payload does not decode.
    #[error("accumulator file does not decode: {0}")]
    Decode(String),
    /// A realization added twice.
    #[error("realization {0} is already included")]
    Duplicate(u64),
    /// States of different studies or cases.
    #[error("cannot merge: {0}")]
    Mismatch(String),
}

impl CaseState {
    /// An empty state with `blocks` blocks of `times` observation times each.
    #[must_use]
    pub fn new(fingerprint: &str, case: &str, blocks: usize, times: usize) -> Self {
        CaseState {
            fingerprint: fingerprint.to_string(),
            case: case.to_string(),
            done: RealizationSet::default(),
            blocks: vec![Tally::new(times); blocks.max(1)],
        }
    }

    /// Adds realization `r`'s tally to its block.
    pub fn add(&mut self, r: u64, tally: &Tally) -> Result<(), StateError> {
        if !self.done.insert(r) {
            return Err(StateError::Duplicate(r));
        }
        let g = (r % self.blocks.len() as u64) as usize;
        self.blocks[g].merge(tally);
        Ok(())
    }

    /// Adds another state of the same study and case with disjoint realizations.
    pub fn merge(&mut self, other: &CaseState) -> Result<(), StateError> {
        if other.fingerprint != self.fingerprint {
            return Err(StateError::Mismatch(format!(
                "states belong to different studies ({} vs {})",
                self.fingerprint, other.fingerprint
            )));
        }
        if other.case != self.case || other.blocks.len() != self.blocks.len() {
            return Err(StateError::Mismatch(format!(
                "case {} vs {}",
                self.case, other.case
            )));
        }
        if let Some(r) = self.done.first_common(&other.done) {
            return Err(StateError::Duplicate(r));
        }
        self.done.extend(&other.done);
        for (a, b) in self.blocks.iter_mut().zip(&other.blocks) {
            a.merge(b);
        }
        Ok(())
    }

    /// The further grids' tallies of every block and time (all empty with one grid).
    fn grid_tallies(&self) -> GridTallies {
        (self.blocks.iter())
            .map(|b| {
                b.times
                    .iter()
                    .map(|t| t.correlation_grids.clone())
                    .collect()
            })
            .collect()
    }

    /// The self-checking byte form (see the module docs).
    #[must_use]
    pub fn encode(&self) -> Vec<u8> {
        let mut payload = postcard::to_stdvec(self).expect("in-memory state always serializes");
        let grids = self.grid_tallies();
        let further = grids.iter().flatten().any(|g| !g.is_empty());
        if further {
            payload.extend(postcard::to_stdvec(&grids).expect("in-memory tallies serialize"));
        }
        let format = if further { FORMAT_GRIDS } else { FORMAT };
        let mut out = Vec::with_capacity(payload.len() + 24);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&format.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
        out.extend_from_slice(&payload);
        out
    }

    /// Parses [`CaseState::encode`]'s output.
    pub fn decode(bytes: &[u8]) -> Result<Self, StateError> {
        if bytes.len() < 8 || &bytes[..8] != MAGIC {
            return Err(StateError::Magic);
        }
        let header = 8 + 4 + 8 + 4;
        if bytes.len() < header {
            return Err(StateError::Truncated {
                found: bytes.len(),
                expected: header,
            });
        }
        let word = |a: usize, b: usize| -> &[u8] { &bytes[a..b] };
        let version = u32::from_le_bytes(word(8, 12).try_into().map_err(|_| StateError::Magic)?);
        if version != FORMAT && version != FORMAT_GRIDS {
            return Err(StateError::Version(version));
        }
        let len =
            u64::from_le_bytes(word(12, 20).try_into().map_err(|_| StateError::Magic)?) as usize;
        let crc = u32::from_le_bytes(word(20, 24).try_into().map_err(|_| StateError::Magic)?);
        let expected = header.saturating_add(len);
        if bytes.len() != expected {
            return Err(StateError::Truncated {
                found: bytes.len(),
                expected,
            });
        }
        let payload = &bytes[header..];
        if crc32fast::hash(payload) != crc {
            return Err(StateError::Checksum);
        }
        let decode = |e: postcard::Error| StateError::Decode(e.to_string());
        if version == FORMAT {
            return postcard::from_bytes(payload).map_err(decode);
        }
        let (mut state, rest): (CaseState, _) =
            postcard::take_from_bytes(payload).map_err(decode)?;
        let grids: GridTallies = postcard::from_bytes(rest).map_err(decode)?;
        let shape = |g: &GridTallies| g.iter().map(Vec::len).collect::<Vec<_>>();
        if shape(&grids) != shape(&state.grid_tallies()) {
            return Err(StateError::Decode(
                "the correlation grids' tallies do not match the blocks".into(),
            ));
        }
        for (block, times) in state.blocks.iter_mut().zip(grids) {
            for (t, g) in block.times.iter_mut().zip(times) {
                t.correlation_grids = g;
            }
        }
        Ok(state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_corruption() {
        let mut s = CaseState::new("abc", "delta_0.004", 4, 3);
        let mut t = Tally::new(3);
        t.realizations = 1;
        t.times[1].energy.add(0.25);
        s.add(5, &t).unwrap();
        assert_eq!(s.add(5, &t), Err(StateError::Duplicate(5)));
        let bytes = s.encode();
        assert_eq!(CaseState::decode(&bytes).unwrap(), s);
        assert!(matches!(
            CaseState::decode(&bytes[..bytes.len() - 3]),
            Err(StateError::Truncated { .. })
        ));
        let mut bad = bytes.clone();
        let last = bad.len() - 1;
        bad[last] ^= 1;
        assert_eq!(CaseState::decode(&bad), Err(StateError::Checksum));
        assert_eq!(
            CaseState::decode(b"hello world, not a state"),
            Err(StateError::Magic)
        );
    }

    #[test]
    fn further_grids_round_trip_as_format_3_and_one_grid_stays_format_2() {
        let mut s = CaseState::new("abc", "delta_0.004", 2, 2);
        let mut t = Tally::new(2);
        t.realizations = 1;
        t.times[0].energy.add(0.5);
        s.add(0, &t).unwrap();
        let one = s.encode();
        assert_eq!(u32::from_le_bytes(one[8..12].try_into().unwrap()), 2);
        // format 2 is the plain payload of the state
        assert_eq!(&one[24..], &postcard::to_stdvec(&s).unwrap()[..]);
        let mut g = CorrelationTally {
            realizations: 1,
            occupied: 7,
            ..Default::default()
        };
        g.density_acf.push(11);
        t.times[1].correlation_grids = vec![g.clone(), CorrelationTally::default()];
        s.add(1, &t).unwrap();
        let two = s.encode();
        assert_eq!(u32::from_le_bytes(two[8..12].try_into().unwrap()), 3);
        let back = CaseState::decode(&two).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.blocks[1].times[1].correlation_grids[0], g);
        assert_eq!(
            CaseState::decode(&one).unwrap().blocks[1].times[1].correlation_grids,
            []
        );
        let mut old = one.clone();
        old[8..12].copy_from_slice(&1u32.to_le_bytes());
        assert_eq!(CaseState::decode(&old), Err(StateError::Version(1)));
    }

    #[test]
    fn merge_refuses_overlap_and_other_studies() {
        let mut a = CaseState::new("x", "c", 2, 1);
        let mut b = CaseState::new("x", "c", 2, 1);
        let t = Tally {
            realizations: 1,
            times: vec![Default::default()],
        };
        a.add(0, &t).unwrap();
        b.add(1, &t).unwrap();
        let mut c = a.clone();
        c.merge(&b).unwrap();
        assert_eq!(c.done.len(), 2);
        assert_eq!(c.merge(&b), Err(StateError::Duplicate(1)));
        let other = CaseState::new("y", "c", 2, 1);
        assert!(matches!(a.merge(&other), Err(StateError::Mismatch(_))));
    }
}
