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
