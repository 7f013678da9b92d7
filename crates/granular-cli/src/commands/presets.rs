//! `granular presets`: the embedded presets, or one of them.

use crate::failure::input;
use granular_api::presets;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Print this preset's TOML.
    pub name: Option<String>,
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    match a.name {
        Some(name) => {
            let text = presets::get(&name).ok_or_else(|| {
                input(format!(
                    "unknown preset '{name}' (presets: {})",
                    presets::names()
                ))
            })?;
            out!("{text}");
        }
        None => {
            let width = presets::PRESETS
                .iter()
                .map(|(n, _)| n.len())
                .max()
                .unwrap_or(0);
            for (name, text) in presets::PRESETS {
                let desc = text
                    .lines()
                    .find_map(|l| l.strip_prefix("description = "))
                    .map(|d| d.trim_matches('"'))
                    .unwrap_or("");
                outln!("{name:width$}  {desc}");
            }
        }
    }
    Ok(())
}
