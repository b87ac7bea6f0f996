//! `report.pdf`: the HTML page printed to A4 by a headless Chromium. Chromium is found
//! on PATH; without one this is a clear error (the caller exits 1).

use std::path::{Path, PathBuf};
use std::process::Command;

use super::error::ReportError;

/// A browser profile folder of its own for each print, removed afterwards, so no state
/// of an earlier run (or of the user's browser) reaches the PDF.
struct FreshProfile(PathBuf);

impl FreshProfile {
    fn create() -> Result<FreshProfile, ReportError> {
        static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("regpipe-chromium-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).map_err(|source| ReportError::Io { context: format!("cannot create {}", dir.display()), source })?;
        Ok(FreshProfile(dir))
    }
}

impl Drop for FreshProfile {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

const BROWSERS: [&str; 4] = ["chromium", "chromium-browser", "google-chrome", "google-chrome-stable"];

/// The first Chromium-like browser on PATH.
pub fn find_chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    BROWSERS.iter().find_map(|name| std::env::split_paths(&path).map(|dir| dir.join(name)).find(|candidate| is_executable(candidate)))
}

fn is_executable(path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        path.metadata().is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    }
    #[cfg(not(unix))]
    {
        path.is_file()
    }
}

/// Headless, offline, and without the header and footer Chromium prints by default
/// (date, the file's absolute path, page numbers): the report's own title heads page 1.
/// Chromium spells the last switch two ways across versions (the newer first); a version
/// ignores the spelling it does not know.
const PRINT_FLAGS: [&str; 10] = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-pdf-header-footer",
    "--print-to-pdf-no-header",
];

/// Prints `html_path` to `pdf_path` (A4 from the page's print CSS, no header or footer).
pub fn print_pdf(html_path: &Path, pdf_path: &Path) -> Result<(), ReportError> {
    let browser = find_chromium().ok_or_else(|| ReportError::NoChromium { looked_for: BROWSERS.join(", ") })?;
    let html = std::fs::canonicalize(html_path).map_err(|source| ReportError::Io { context: format!("cannot find {}", html_path.display()), source })?;
    let profile = FreshProfile::create()?;
    let output = Command::new(&browser)
        .args(PRINT_FLAGS)
        .arg(format!("--user-data-dir={}", profile.0.display()))
        .arg(format!("--print-to-pdf={}", pdf_path.display()))
        .arg(format!("file://{}", html.display()))
        .output()
        .map_err(|source| ReportError::Io { context: format!("cannot start {}", browser.display()), source })?;
    let produced = pdf_path.metadata().is_ok_and(|m| m.len() > 0);
    if !output.status.success() || !produced {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let last_lines: Vec<&str> = stderr.lines().rev().take(3).collect();
        return Err(ReportError::PrintFailed {
            browser: browser.display().to_string(),
            html: html.display().to_string(),
            status: if produced { output.status.to_string() } else { format!("{}, no PDF written", output.status) },
            stderr: last_lines.into_iter().rev().collect::<Vec<_>>().join(" | "),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prints_without_header_and_footer_in_either_spelling() {
        assert!(PRINT_FLAGS.contains(&"--no-pdf-header-footer"));
        assert!(PRINT_FLAGS.contains(&"--print-to-pdf-no-header"));
        assert!(PRINT_FLAGS.contains(&"--headless"));
    }
}
