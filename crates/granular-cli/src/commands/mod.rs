//! One module per command, each with its flags (`Args`) and `exec`: the flags are
//! resolved into a plan of the library API, the plan is executed, and what it did is
//! printed. Commands share flag structs (`crate::flags`) and plans, never each other's
//! flags: `reproduce` composes the run, analyze and figures plans.

pub mod analyze;
pub mod bench;
pub mod figures;
pub mod merge;
pub mod presets;
pub mod reproduce;
pub mod run;
pub mod simulate;
pub mod slurm;
pub mod spacetime;
pub mod status;
pub mod validate;
