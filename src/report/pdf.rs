//! The report as PDF: report.html printed by a headless Chromium, through a
//! temporary name.

use std::path::Path;

use crate::Error;

/// Print DIR/report.html to DIR/report.pdf with the browser's own print
/// (headless Chromium), through a temporary name.
pub fn print_pdf(dir: &Path) -> Result<(), Error> {
    let html = std::fs::canonicalize(dir.join("report.html"))
        .map_err(|e| Error::io(&dir.join("report.html"), e))?;
    let browser = ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .flat_map(|n| {
            std::env::var("PATH")
                .unwrap_or_default()
                .split(':')
                .map(move |d| Path::new(d).join(n))
                .collect::<Vec<_>>()
        })
        .find(|p| p.is_file())
        .ok_or_else(|| {
            Error::program(
                "--pdf",
                "needs Chromium (`chromium` on PATH; Debian: apt-get install chromium)",
            )
        })?;
    let tmp = html.with_file_name(".report.pdf.tmp");
    let out = std::process::Command::new(&browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-pdf-header-footer",
        ])
        .arg(format!("--print-to-pdf={}", tmp.display()))
        .arg(format!("file://{}", html.display()))
        .output()
        .map_err(|e| Error::program(browser.display(), e))?;
    let ok = std::fs::read(&tmp)
        .map(|b| b.starts_with(b"%PDF"))
        .unwrap_or(false);
    if !out.status.success() || !ok {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::program(
            browser.display(),
            format!(
                "could not print the report: {}",
                String::from_utf8_lossy(&out.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            ),
        ));
    }
    std::fs::rename(&tmp, dir.join("report.pdf"))
        .map_err(|e| Error::io(dir.join("report.pdf"), e))?;
    super::files::add_run_outputs(dir, &["report.pdf"])
}
