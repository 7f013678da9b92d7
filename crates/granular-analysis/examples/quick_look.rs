//! A quick look at a run directory without jackknife replicas: the estimates with
//! fit-based errors, their statuses and fit ranges, and (with `--figures`) the
//! figures. `granular analyze` is the real command; this is for iterating on the
//! estimators.
//!
//! ```text
//! cargo run --release -p granular-analysis --example quick_look -- RUN_DIR [--figures]
//! ```

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().ok_or("usage: quick_look RUN_DIR [--figures]")?);
    let figures = args.any(|a| a == "--figures");
    let data = granular_analysis::data::Dataset::open(&dir)?.data;
    let est = granular_analysis::estimate_all(&data);
    for e in &est.items {
        println!(
            "{:<26} {:>10} {:>9}  {:<17} {}",
            e.key.to_string(),
            e.value.map_or("-".into(), |v| format!("{v:.4}")),
            e.fit_se.map_or("-".into(), |v| format!("{v:.4}")),
            e.status.label(),
            e.range_text()
        );
        if let Some(r) = &e.reason {
            println!("{:28}reason: {r}", "");
        }
        for n in &e.notes {
            if !n.starts_with("secondary") {
                println!("{:28}note: {n}", "");
            }
        }
        for p in &e.parts {
            if p.quality.is_some() {
                println!(
                    "{:28}part {}: {:.4} ± {:.4} q={:.3} {:?}",
                    "",
                    p.who(),
                    p.value,
                    p.se,
                    p.quality.unwrap_or(f64::NAN),
                    p.status
                );
            }
        }
    }
    if figures {
        let files = granular_analysis::figures::draw_all(&data, &est, &dir.join("figures"))?;
        println!("wrote {} figure files", files.len());
    }
    Ok(())
}
