//! `granular merge`: combine shards.

use crate::cli::MergeArgs;
use crate::commands::program;
use crate::failure::from_driver;
use granular_ensemble::driver;

pub fn run(a: MergeArgs) -> anyhow::Result<()> {
    let s = driver::merge(&a.dirs, &a.out, &program()).map_err(from_driver)?;
    println!(
        "merged {} run director{} into {}",
        a.dirs.len(),
        if a.dirs.len() == 1 { "y" } else { "ies" },
        s.dir.display()
    );
    for (case, done) in &s.cases {
        println!("  {case}: {done} realization(s)");
    }
    Ok(())
}
