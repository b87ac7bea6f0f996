//! How the files a study reads are named in what it writes. Both the graph (the experiment
//! file in the report's inputs) and the `[report] ensemble` reader (the ensemble file in
//! the report's command) name files so.

/// How the experiment file is named in the report: as given when relative, else by name
/// (the report must not depend on where the project sits on disk).
pub fn display_path(path: &std::path::Path) -> String {
    if path.is_relative() { path.display().to_string() } else { path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default() }
}
