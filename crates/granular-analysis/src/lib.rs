//! Analysis of granular-gas runs; [`theory`] holds the exact sticky-gas results the runs are validated against.

pub mod theory;
