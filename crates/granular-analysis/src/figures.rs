//! Figures.
/// File stems of the figures.
pub const FIGURE_NAMES: [&str; 10] = [
    "fig01_sigma",
    "fig02_sigma_collapse",
    "fig03_uc2",
    "fig04_sigma_max",
    "fig05_fragmentation_delta",
    "fig06_fragmentation_size",
    "fig07_cluster_number",
    "fig08_large_m_collapse",
    "fig09_small_m_collapse",
    "fig10_energy",
];
/// Captions.
pub const FIGURE_CAPTIONS: [&str; 10] = ["a"; 10];
/// Draw.
pub fn draw_all(
    _d: &crate::StudyData,
    _e: &crate::Estimates,
    _o: &std::path::Path,
) -> Result<Vec<std::path::PathBuf>, crate::AnalysisError> {
    Ok(vec![])
}
