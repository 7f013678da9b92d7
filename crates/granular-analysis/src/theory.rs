//! Exact sticky-gas results (FMP 2000): reserved for the theory module written
//! separately. This file is an empty placeholder so that `pub mod theory;` compiles;
//! the analysis reaches these results only through [`crate::exact`].
