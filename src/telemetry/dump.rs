//! Writing the monitor's state: `.hgrm` percentile dumps, the JSON summary and
//! (via `plot`) the latency plot, each atomically (temporary file, then rename).

use std::io;
use std::path::{Path, PathBuf};

use super::atomic::atomic_write;
use super::hgrm::{percentile_distribution, HGRM_TICKS_PER_HALF_DISTANCE, HGRM_VALUE_SCALE};
use super::metric::Metric;
use super::monitor::Monitor;
use super::run::SUMMARY_FILE;

impl Monitor {
    /// Writes `dir/<metric>.hgrm` for every [`Metric`] (values in µs, the
    /// HdrHistogram plotter's format); returns the files in [`Metric::ALL`] order.
    pub fn write_hgrm(&self, dir: &Path) -> io::Result<Vec<PathBuf>> {
        Metric::ALL
            .iter()
            .map(|&m| {
                let path = dir.join(m.file_name());
                let text = percentile_distribution(
                    &self.histogram(m).hist,
                    HGRM_TICKS_PER_HALF_DISTANCE,
                    HGRM_VALUE_SCALE,
                );
                atomic_write(&path, text.as_bytes()).map(|()| path)
            })
            .collect()
    }

    /// Writes [`Monitor::summary`] as pretty JSON to `path`.
    pub fn write_summary(&self, path: &Path) -> io::Result<()> {
        let json = serde_json::to_string_pretty(&self.summary()).map_err(io::Error::other)?;
        atomic_write(path, format!("{json}\n").as_bytes())
    }

    /// Writes everything into `dir`: the `.hgrm` dumps, `summary.json` and
    /// the latency plot; returns the files written.
    pub fn write_dumps(&self, dir: &Path) -> io::Result<Vec<PathBuf>> {
        let mut files = self.write_hgrm(dir)?;
        let summary = dir.join(SUMMARY_FILE);
        self.write_summary(&summary)?;
        files.push(summary);
        files.extend(self.write_plot(dir)?);
        Ok(files)
    }
}
