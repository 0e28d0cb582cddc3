//! Scenario files (`config/scenarios/*.toml`): the footsteps, timing, W_e relaxation,
//! body heights, preview-control weights and obstacles of one walking experiment.
//!
//! Parsed with serde (`deny_unknown_fields`) and validated once at start-up; a refused
//! file yields a [`ScenarioError`] naming the file and every problem found (key and
//! reason). Every key is required unless its doc comment says otherwise. Frames: world,
//! x forward, y left, z up, ground at z = 0. This module never runs in the tick.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::Deserialize;

pub use super::scenario_validate::validate;

/// One problem in a scenario file: the dotted key (`footsteps.steps[2].length_m`) and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// Dotted key path; for a parse error the best key found and the line.
    pub key: String,
    /// Human-readable reason.
    pub reason: String,
}

/// A refused scenario file: the file and every problem found in it.
#[derive(Debug, thiserror::Error)]
pub struct ScenarioError {
    /// The scenario file (or the name looked up).
    pub file: PathBuf,
    /// Every problem found; never empty.
    pub problems: Vec<Problem>,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.problems.len();
        writeln!(
            f,
            "scenario {}: {n} problem{}",
            self.file.display(),
            if n == 1 { "" } else { "s" }
        )?;
        for p in &self.problems {
            writeln!(f, "  {}: {}: {}", self.file.display(), p.key, p.reason)?;
        }
        Ok(())
    }
}

/// Which leg: `"left"` (index 0) or `"right"` (index 1).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum LegName {
    /// Left leg, index 0.
    Left,
    /// Right leg, index 1.
    Right,
}

impl LegName {
    /// Leg index: 0 = left, 1 = right.
    pub fn index(self) -> usize {
        match self {
            LegName::Left => 0,
            LegName::Right => 1,
        }
    }
}

/// A Cartesian DoF of a sole task, in W_e order `vx vy vz wx wy wz` (pelvis axes).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum CartesianDof {
    /// Translation along x (index 0).
    X,
    /// Translation along y (index 1).
    Y,
    /// Translation along z (index 2).
    Z,
    /// Rotation about x (index 3).
    Wx,
    /// Rotation about y (index 4).
    Wy,
    /// Rotation about z (index 5).
    Wz,
}

impl CartesianDof {
    /// Index of this DoF inside one sole's 6 W_e entries.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// A whole scenario file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Scenario name; equals the file stem (`cross_legged`).
    pub name: String,
    /// One-line description for reports.
    pub description: String,
    /// Landing modification (paper eq 31) allowed in swings whose planned landing comes
    /// within `landing_margin_m` of an obstacle.
    pub landing_modification: bool,
    /// Margin (m) around the foot rectangle for arming landing modification; the
    /// controller's d_s.
    pub landing_margin_m: f64,
    /// Phase durations.
    pub timing: TimingSpec,
    /// Initial feet, first swing leg, swing clearance.
    pub feet: FeetSpec,
    /// The footstep list.
    pub footsteps: FootstepsSpec,
    /// W_e schedule (paper Sec II-A.1).
    pub weights: WeightsSpec,
    /// Body heights for the cart-table model and the pelvis.
    pub body: BodySpec,
    /// Preview control (Kajita et al. 2003).
    pub preview: PreviewSpec,
    /// Obstacle boxes in the world frame. Optional: none if absent.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
}

/// Phase durations (s); each a whole number of periods.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimingSpec {
    /// Generator period (s); must equal the controller's.
    pub period_s: f64,
    /// Opening double-support hold (s), ZMP between the feet; longer than the preview
    /// horizon.
    pub initial_hold_s: f64,
    /// Double support before every step (s); the ZMP moves onto the next support foot.
    pub double_support_s: f64,
    /// Single support (swing) of every step (s).
    pub single_support_s: f64,
    /// Closing double-support hold after the last step's weight transfer (s).
    pub final_hold_s: f64,
}

/// Initial feet and swing height.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FeetSpec {
    /// Lateral distance between the ankle axes at the start (m); the centre line is y = 0.
    pub initial_spacing_m: f64,
    /// Leg that swings first; legs alternate.
    pub first_swing_leg: LegName,
    /// Peak height of the sole above the ground in swing (m).
    pub clearance_m: f64,
}

/// Footsteps as step lengths from the previous footstep.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FootstepsSpec {
    /// Steps in order; step k lands `length_m` ahead (x) of footstep k − 1 (the
    /// initial feet count as footstep −1 at x = 0).
    pub steps: Vec<StepSpec>,
    /// Append a closing step that brings the trailing foot alongside the last
    /// footstep at the initial width, so the run ends feet side by side.
    pub closing_step: bool,
}

/// One step of the list.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StepSpec {
    /// Forward spacing from the previous footstep to this one (m).
    pub length_m: f64,
    /// Lateral offset of this footstep towards the centre line (m), from the leg's
    /// initial y. Optional, default 0.
    #[serde(default)]
    pub inward_m: f64,
}

/// W_e schedule: relaxed entries drop to `relaxed` during swing, cubic blends at both ends.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WeightsSpec {
    /// Default W_e diagonal entry (all 12).
    pub default: f64,
    /// Relaxed W_e entry in mid-swing.
    pub relaxed: f64,
    /// Duration of each cubic blend (s), at lift-off and before touchdown.
    pub blend_s: f64,
    /// Swing sole DoFs relaxed during swing.
    pub relaxed_swing: Vec<CartesianDof>,
    /// Support sole DoFs relaxed during swing.
    pub relaxed_support: Vec<CartesianDof>,
}

/// Body heights above the soles (ground).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Cart-table height z_c of the CoM above the sole (m).
    pub com_height_m: f64,
    /// Pelvis (Waist frame) height above the soles (m).
    pub pelvis_height_m: f64,
    /// Pelvis = CoM − this offset, horizontal, in pelvis axes (m).
    pub pelvis_offset_from_com_m: [f64; 2],
}

/// Preview control weights and horizon.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PreviewSpec {
    /// Preview horizon (s); a whole number of periods.
    pub horizon_s: f64,
    /// Weight on the ZMP error (1/m²).
    pub q: f64,
    /// Weight on the jerk increment (s⁶/m²).
    pub r: f64,
}

/// An obstacle box standing in the world frame.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Name for metrics and plots; unique in the file.
    pub name: String,
    /// Box centre in the world frame (m).
    pub center_m: [f64; 3],
    /// Full box size along its own x, y, z axes (m).
    pub size_m: [f64; 3],
    /// Rotation of the box about world z (rad).
    pub yaw_rad: f64,
}

impl ScenarioSpec {
    /// Parses and validates TOML text; `file` only labels the errors.
    pub fn from_toml_str(source: &str, file: &Path) -> Result<Self, ScenarioError> {
        let spec: ScenarioSpec = toml::from_str(source).map_err(|e| ScenarioError {
            file: file.to_path_buf(),
            problems: vec![Problem {
                key: key_at(source, e.span(), e.message()),
                reason: e.message().to_string(),
            }],
        })?;
        let problems = validate(&spec);
        if problems.is_empty() {
            Ok(spec)
        } else {
            Err(ScenarioError {
                file: file.to_path_buf(),
                problems,
            })
        }
    }
}

/// Reads, parses and validates one scenario file.
pub fn load_scenario(path: impl AsRef<Path>) -> Result<ScenarioSpec, ScenarioError> {
    let path = path.as_ref();
    let source = std::fs::read_to_string(path).map_err(|e| ScenarioError {
        file: path.to_path_buf(),
        problems: vec![Problem {
            key: "(file)".into(),
            reason: format!("cannot read: {e}"),
        }],
    })?;
    ScenarioSpec::from_toml_str(&source, path)
}

/// The crate's scenario folder, `config/scenarios/` under the package root.
pub fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("config")
        .join("scenarios")
}

/// Loads `dir/<name>.toml` and checks that its `name` key equals `name`.
pub fn load_scenario_named(dir: &Path, name: &str) -> Result<ScenarioSpec, ScenarioError> {
    let valid = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if !valid {
        return Err(ScenarioError {
            file: dir.join(name),
            problems: vec![Problem {
                key: "(name)".into(),
                reason: format!(
                    "{name:?} is not a scenario name ([a-z0-9_]+); known: {:?}",
                    list_scenarios(dir)
                ),
            }],
        });
    }
    let path = dir.join(format!("{name}.toml"));
    if !path.is_file() {
        return Err(ScenarioError {
            file: path,
            problems: vec![Problem {
                key: "(name)".into(),
                reason: format!("no scenario {name:?}; known: {:?}", list_scenarios(dir)),
            }],
        });
    }
    let spec = load_scenario(&path)?;
    if spec.name != name {
        return Err(ScenarioError {
            file: path,
            problems: vec![Problem {
                key: "name".into(),
                reason: format!("{:?} differs from the file name {name:?}", spec.name),
            }],
        });
    }
    Ok(spec)
}

/// Names (file stems) of the `*.toml` files in `dir`, sorted.
pub fn list_scenarios(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter_map(|p| p.file_stem().and_then(|s| s.to_str()).map(str::to_string))
        .collect();
    names.sort();
    names
}

/// Best-effort dotted key for a parse error at `span`: the last `[table]` header above
/// it plus the key written on that line, with the line number.
fn key_at(source: &str, span: Option<std::ops::Range<usize>>, message: &str) -> String {
    let Some(span) = span else {
        return "(document)".into();
    };
    let start = span.start.min(source.len());
    let before = source.get(..start).unwrap_or("");
    let line_no = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line_end = source
        .get(start..)
        .and_then(|s| s.find('\n'))
        .map_or(source.len(), |i| start + i);
    let line = source.get(line_start..line_end).unwrap_or("");
    // A missing key is reported on its table's header line.
    let header = |l: &str| l.trim_matches(|c| c == '[' || c == ']').trim().to_string();
    let table = if line.trim_start().starts_with('[') {
        Some(header(line.trim()))
    } else {
        before
            .lines()
            .rev()
            .map(str::trim)
            .find(|l| l.starts_with('['))
            .map(header)
    };
    let missing = message
        .strip_prefix("missing field `")
        .and_then(|m| m.split('`').next());
    // The span itself when it is a bare key (unknown field), else the key whose `=`
    // is nearest before the error column (bad value).
    let span_text = source
        .get(span.clone())
        .unwrap_or("")
        .trim()
        .trim_matches('"');
    let followed_by_equals = source
        .get(span.end..)
        .is_some_and(|rest| rest.trim_start().starts_with('='));
    let bare = followed_by_equals
        && !span_text.is_empty()
        && span_text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    let head = line.get(..start - line_start).unwrap_or(line);
    let key = if let Some(m) = missing {
        m
    } else if bare {
        span_text
    } else {
        head.rsplit_once('=')
            .map_or("", |(k, _)| k)
            .rsplit(|c: char| c == '{' || c == ',' || c.is_whitespace())
            .find(|s| !s.is_empty())
            .unwrap_or("")
            .trim_matches('"')
    };
    let dotted = match (table, key.is_empty()) {
        (Some(t), false) => format!("{t}.{key}"),
        (Some(t), true) => t,
        (None, false) => key.to_string(),
        (None, true) => "(document)".into(),
    };
    format!("{dotted} (line {line_no})")
}
