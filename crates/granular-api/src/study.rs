//! Which study to run: a configuration file, an embedded preset, or configuration text,
//! loaded, checked and resolved into a [`Study`].

use crate::error::{Error, input};
use crate::{presets, program};
use granular_ensemble::config::Config;
use granular_ensemble::driver;
use granular_ensemble::study::Study;
use std::path::PathBuf;

/// Where a study's configuration comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StudySource {
    /// A TOML file.
    File(PathBuf),
    /// An embedded preset (see [`presets::PRESETS`]).
    Preset(String),
    /// TOML text; `origin` names it in messages.
    Text {
        /// The configuration.
        toml: String,
        /// What messages call it.
        origin: String,
    },
}

impl Default for StudySource {
    /// The default preset, `quick`.
    fn default() -> Self {
        StudySource::Preset(presets::DEFAULT.to_string())
    }
}

impl StudySource {
    /// The study a front end named by a configuration file or a preset name: at most
    /// one of them, `None` if neither (the caller decides what that means).
    pub fn choose(config: Option<PathBuf>, preset: Option<String>) -> Result<Option<Self>, Error> {
        match (config, preset) {
            (Some(_), Some(_)) => Err(input("give a CONFIG file or --preset, not both")),
            (Some(path), None) => Ok(Some(StudySource::File(path))),
            (None, Some(name)) => Ok(Some(StudySource::Preset(name))),
            (None, None) => Ok(None),
        }
    }

    /// What messages call the study: the file's path, `preset NAME`, or the text's
    /// origin.
    #[must_use]
    pub fn origin(&self) -> String {
        match self {
            StudySource::File(path) => path.display().to_string(),
            StudySource::Preset(name) => format!("preset {name}"),
            StudySource::Text { origin, .. } => origin.clone(),
        }
    }

    /// Loads, checks and resolves the study; an error names the file (or preset) and
    /// the key.
    pub fn load(&self) -> Result<Study, Error> {
        let origin = self.origin();
        let config = match self {
            StudySource::File(path) => driver::load_config(path).map_err(|e| input(e.0))?,
            StudySource::Preset(name) => {
                let text = presets::get(name).ok_or_else(|| {
                    input(format!(
                        "unknown preset '{name}' (presets: {})",
                        presets::names()
                    ))
                })?;
                Config::from_toml(text, &origin).map_err(|e| input(e.0))?
            }
            StudySource::Text { toml, .. } => {
                Config::from_toml(toml, &origin).map_err(|e| input(e.0))?
            }
        };
        Study::new(&config, program()).map_err(|e| input(format!("{origin}: {}", e.0)))
    }
}

/// A fresh directory `runs/<name>-<UTC time>` (with `-2`, `-3`, ... if taken), relative
/// to the current directory.
#[must_use]
pub fn default_out(name: &str) -> PathBuf {
    let stamp: String = granular_ensemble::rundir::now_rfc3339()
        .chars()
        .filter(|c| c.is_ascii_digit() || *c == 'T')
        .collect::<String>()
        .replace('T', "-");
    let base = PathBuf::from("runs").join(format!("{name}-{stamp}"));
    let mut out = base.clone();
    let mut k = 1;
    while out.exists() {
        k += 1;
        out = PathBuf::from(format!("{}-{k}", base.display()));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_and_a_preset_are_refused_together() {
        let e = StudySource::choose(Some("a.toml".into()), Some("quick".into())).unwrap_err();
        assert_eq!(e.to_string(), "give a CONFIG file or --preset, not both");
        assert_eq!(StudySource::choose(None, None).unwrap(), None);
    }

    #[test]
    fn presets_and_text_load() {
        let quick = StudySource::default().load().unwrap();
        assert_eq!(quick.name(), "quick");
        let e = StudySource::Preset("huge".into()).load().unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "unknown preset 'huge' (presets: {})",
                crate::presets::names()
            )
        );
        let e = StudySource::Text {
            toml: "version = 1\n[system]\nn = 1\n".into(),
            origin: "inline".into(),
        }
        .load()
        .unwrap_err();
        assert!(e.is_input());
        assert!(e.to_string().starts_with("inline: "), "{e}");
    }
}
