//! Study presets embedded in the program (the files under `presets/`).

/// `(name, TOML text)` of every preset; the first is the default.
pub const PRESETS: &[(&str, &str)] = &[
    ("quick", include_str!("../../../presets/quick.toml")),
    ("paper", include_str!("../../../presets/paper.toml")),
    ("study", include_str!("../../../presets/study.toml")),
    ("deep", include_str!("../../../presets/deep.toml")),
    ("crossover", include_str!("../../../presets/crossover.toml")),
    ("chi", include_str!("../../../presets/chi.toml")),
    (
        "chi-tabulated",
        include_str!("../../../presets/chi-tabulated.toml"),
    ),
    (
        "universality",
        include_str!("../../../presets/universality.toml"),
    ),
    (
        "finite-size",
        include_str!("../../../presets/finite-size.toml"),
    ),
];

/// The preset a bare `granular run` runs.
pub const DEFAULT: &str = "quick";

/// The text of preset `name`.
#[must_use]
pub fn get(name: &str) -> Option<&'static str> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Names of all presets, comma separated.
#[must_use]
pub fn names() -> String {
    PRESETS
        .iter()
        .map(|(n, _)| *n)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every preset is a valid study named as it is listed, with a description.
    #[test]
    fn every_preset_loads_under_its_name() {
        for (name, text) in PRESETS {
            let config = granular_ensemble::config::Config::from_toml(text, name)
                .and_then(|c| c.resolve())
                .unwrap_or_else(|e| panic!("preset {name}: {e}"));
            assert_eq!(config.name.as_deref(), Some(*name));
            assert!(config.description.is_some(), "preset {name}");
            assert!(!config.cases().unwrap_or_default().is_empty(), "{name}");
        }
    }
}
