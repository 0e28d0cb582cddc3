//! Setup-time error type: a file and every problem found in it.

use std::fmt;
use std::path::PathBuf;

/// One problem in a config file: the dotted key (`segments[3].radius_m`) and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    pub key: String,
    pub reason: String,
}

/// A refused config: the file and every problem found, in file order where possible.
#[derive(Debug, thiserror::Error)]
pub struct ConfigError {
    pub file: PathBuf,
    pub problems: Vec<Problem>,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{}: {} problem{}",
            self.file.display(),
            self.problems.len(),
            if self.problems.len() == 1 { "" } else { "s" }
        )?;
        for p in &self.problems {
            writeln!(f, "  {}: {}: {}", self.file.display(), p.key, p.reason)?;
        }
        Ok(())
    }
}

/// Collects problems while validating.
#[derive(Default)]
pub(crate) struct Problems(pub Vec<Problem>);

impl Problems {
    pub fn push(&mut self, key: impl Into<String>, reason: impl Into<String>) {
        self.0.push(Problem {
            key: key.into(),
            reason: reason.into(),
        });
    }

    /// Checks `value` is finite and inside `[min, max]` (either bound optional).
    pub fn range(&mut self, key: &str, value: f64, min: Option<f64>, max: Option<f64>) {
        if !value.is_finite() {
            self.push(key, format!("{value} is not a finite number"));
        } else if let Some(lo) = min.filter(|lo| value < *lo) {
            self.push(key, format!("{value} is below the minimum {lo}"));
        } else if let Some(hi) = max.filter(|hi| value > *hi) {
            self.push(key, format!("{value} is above the maximum {hi}"));
        }
    }

    /// Checks `value` is finite and strictly positive.
    pub fn positive(&mut self, key: &str, value: f64) {
        if !value.is_finite() || value <= 0.0 {
            self.push(key, format!("{value} must be a finite number > 0"));
        }
    }
}
