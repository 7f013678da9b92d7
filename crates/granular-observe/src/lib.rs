//! Coarse-grained observables of the granular gas (SPEC §2–3).

pub mod table;
