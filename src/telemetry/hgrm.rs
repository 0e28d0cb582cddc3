//! HdrHistogram's standard percentile-distribution text (`.hgrm`), as Java's
//! `Histogram.outputPercentileDistribution(out, 5, 1000.0)` prints it and the
//! HdrHistogram plotter (`plotFiles.html`) reads it, and a parser for it.
//!
//! ```text
//!        Value     Percentile TotalCount 1/(1-Percentile)
//!
//!       12.345 0.000000000000          1           1.00
//!          ...
//!      200.191 1.000000000000       3000
//! #[Mean    =       45.123, StdDeviation   =       10.456]
//! #[Max     =      200.191, Total count    =         3000]
//! #[Buckets =           24, SubBuckets     =         2048]
//! ```

use hdrhistogram::Histogram;

/// Percentile ticks per half distance to 100 % (HdrHistogram's default).
pub const HGRM_TICKS_PER_HALF_DISTANCE: u32 = 5;

/// Output value unit scaling ratio: ns in the histogram, µs in the file.
pub const HGRM_VALUE_SCALE: f64 = 1000.0;

/// A `.hgrm` text that does not parse.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HgrmParseError {
    /// A line is neither a header, a comment nor a `value percentile count
    /// [1/(1-p)]` row.
    #[error("line {line}: {reason}: {text:?}")]
    BadLine {
        /// Line number, from 1.
        line: usize,
        /// The line.
        text: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The `#[...]` footer is missing or incomplete.
    #[error("footer: missing {0}")]
    MissingFooter(&'static str),
}

/// The `#[...]` footer of a `.hgrm` text (values in file units, µs here).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HgrmFooter {
    /// Mean value.
    pub mean: f64,
    /// Standard deviation.
    pub std_deviation: f64,
    /// Largest value.
    pub max: f64,
    /// Values recorded.
    pub total_count: u64,
    /// Buckets of the histogram.
    pub buckets: u64,
    /// Sub-buckets per bucket.
    pub sub_buckets: u64,
}

/// The percentile distribution of `hist` in the standard text format, values
/// divided by `value_scale` and printed with as many decimals as the
/// histogram has significant digits. Allocates; dump-time code.
#[must_use]
pub fn percentile_distribution(
    hist: &Histogram<u64>,
    ticks_per_half_distance: u32,
    value_scale: f64,
) -> String {
    use std::fmt::Write as _;
    let digits = usize::from(hist.sigfig());
    let mut out = String::new();
    // `write!` into a String cannot fail.
    let _ = writeln!(
        out,
        "{:>12} {:>14} {:>10} {:>14}\n",
        "Value", "Percentile", "TotalCount", "1/(1-Percentile)"
    );
    let mut total = 0u64;
    for v in hist.iter_quantiles(ticks_per_half_distance.max(1)) {
        total = total.saturating_add(v.count_since_last_iteration());
        let value = v.value_iterated_to() as f64 / value_scale;
        let q = v.quantile_iterated_to();
        if q < 1.0 {
            let inverse = 1.0 / (1.0 - q);
            let _ = writeln!(out, "{value:12.digits$} {q:2.12} {total:10} {inverse:14.2}");
        } else {
            let _ = writeln!(out, "{value:12.digits$} {q:2.12} {total:10}");
        }
    }
    let max = if hist.is_empty() { 0 } else { hist.max() };
    let _ = writeln!(
        out,
        "#[Mean    = {:12.digits$}, StdDeviation   = {:12.digits$}]",
        hist.mean() / value_scale,
        hist.stdev() / value_scale
    );
    let _ = writeln!(
        out,
        "#[Max     = {:12.digits$}, Total count    = {:12}]",
        max as f64 / value_scale,
        hist.len()
    );
    let _ = writeln!(
        out,
        "#[Buckets = {:12}, SubBuckets     = {:12}]",
        hist.buckets(),
        sub_bucket_count(hist.sigfig())
    );
    out
}

/// Sub-buckets per bucket for `sigfig` digits: the power of two at or above
/// 2·10^sigfig (HdrHistogram's layout; 2048 for 3 digits).
fn sub_bucket_count(sigfig: u8) -> u64 {
    (2 * 10u64.pow(u32::from(sigfig))).next_power_of_two()
}

/// The rows of a `.hgrm` text: `(value, percentile as a fraction 0..=1,
/// total count up to that value)`. Skips the header, blank lines and `#`
/// lines.
pub fn parse_hgrm(text: &str) -> Result<Vec<(f64, f64, u64)>, HgrmParseError> {
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') || trimmed.starts_with("Value") {
            continue;
        }
        let bad = |reason| HgrmParseError::BadLine {
            line: i + 1,
            text: line.to_owned(),
            reason,
        };
        let fields: Vec<&str> = trimmed.split_whitespace().collect();
        let (value, percentile, count) = match fields.as_slice() {
            [v, p, c] | [v, p, c, _] => (v, p, c),
            _ => return Err(bad("expected 3 or 4 fields")),
        };
        let value: f64 = value.parse().map_err(|_| bad("value is not a number"))?;
        let percentile: f64 = percentile
            .parse()
            .map_err(|_| bad("percentile is not a number"))?;
        let count: u64 = count.parse().map_err(|_| bad("count is not an integer"))?;
        if !(0.0..=1.0).contains(&percentile) || !value.is_finite() {
            return Err(bad("value not finite or percentile outside 0..=1"));
        }
        rows.push((value, percentile, count));
    }
    Ok(rows)
}

/// The `#[Mean …]`, `#[Max …]` and `#[Buckets …]` footer of a `.hgrm` text.
pub fn parse_hgrm_footer(text: &str) -> Result<HgrmFooter, HgrmParseError> {
    let mut mean = None;
    let mut std_deviation = None;
    let mut max = None;
    let mut total_count = None;
    let mut buckets = None;
    let mut sub_buckets = None;
    for line in text.lines().map(str::trim).filter(|l| l.starts_with("#[")) {
        let body = line.trim_start_matches("#[").trim_end_matches(']');
        for pair in body.split(',') {
            let Some((key, value)) = pair.split_once('=') else {
                continue;
            };
            let value = value.trim();
            match key.trim() {
                "Mean" => mean = value.parse().ok(),
                "StdDeviation" => std_deviation = value.parse().ok(),
                "Max" => max = value.parse().ok(),
                "Total count" => total_count = value.parse().ok(),
                "Buckets" => buckets = value.parse().ok(),
                "SubBuckets" => sub_buckets = value.parse().ok(),
                _ => {}
            }
        }
    }
    Ok(HgrmFooter {
        mean: mean.ok_or(HgrmParseError::MissingFooter("Mean"))?,
        std_deviation: std_deviation.ok_or(HgrmParseError::MissingFooter("StdDeviation"))?,
        max: max.ok_or(HgrmParseError::MissingFooter("Max"))?,
        total_count: total_count.ok_or(HgrmParseError::MissingFooter("Total count"))?,
        buckets: buckets.ok_or(HgrmParseError::MissingFooter("Buckets"))?,
        sub_buckets: sub_buckets.ok_or(HgrmParseError::MissingFooter("SubBuckets"))?,
    })
}
