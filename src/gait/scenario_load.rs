//! Loading scenario files: read, parse (serde, `deny_unknown_fields`), validate, and
//! look them up by name in `config/scenarios/`. A parse error is reported with the
//! best key found from its position in the text. Setup code only.

use std::path::{Path, PathBuf};

use super::scenario_spec::{Problem, ScenarioError, ScenarioSpec};
use super::scenario_validate::validate;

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
