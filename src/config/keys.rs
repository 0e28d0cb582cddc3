//! Unknown-key detection over the raw TOML tree, so that every misspelt key is
//! reported at once (serde's `deny_unknown_fields` stops at the first).

use super::problems::Problems;
use super::schema::KNOWN_KEYS;

/// Reports every key of `table` (at dotted `path`) that the schema does not know.
pub(crate) fn report_unknown_keys(table: &toml::Table, path: &str, problems: &mut Problems) {
    let Some((_, known)) = KNOWN_KEYS.iter().find(|(p, _)| *p == path) else {
        return;
    };
    for (key, value) in table {
        let full = if path.is_empty() {
            key.clone()
        } else {
            format!("{}.{key}", path.trim_end_matches("[]"))
        };
        if !known.contains(&key.as_str()) {
            let hint = closest(key, known)
                .map(|k| format!(" (did you mean `{k}`?)"))
                .unwrap_or_default();
            problems.push(full, format!("unknown key{hint}"));
            continue;
        }
        let child = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        match value {
            toml::Value::Table(t) => report_unknown_keys(t, &child, problems),
            toml::Value::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    if let toml::Value::Table(t) = item {
                        let elem = format!("{child}[]");
                        let mut sub = Problems::default();
                        report_unknown_keys(t, &elem, &mut sub);
                        for mut p in sub.0 {
                            // `segments.radius` -> `segments[2].radius`
                            p.key = p.key.replacen(&child, &format!("{child}[{i}]"), 1);
                            problems.0.push(p);
                        }
                    }
                }
            }
            _ => {}
        }
    }
}

/// The known key with the smallest edit distance, if it is close enough to be a typo.
fn closest<'a>(key: &str, known: &[&'a str]) -> Option<&'a str> {
    known
        .iter()
        .map(|k| (edit_distance(key, k), *k))
        .filter(|(d, _)| *d <= 3)
        .min()
        .map(|(_, k)| k)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_every_unknown_key_with_its_path() {
        let t: toml::Table = toml::from_str(
            "bogus = 1\n[robot]\nurdff = 'x'\n[[segments]]\nname='a'\nradius = 1\n[[segments]]\nlnk='b'\n",
        )
        .unwrap();
        let mut p = Problems::default();
        report_unknown_keys(&t, "", &mut p);
        let keys: Vec<_> = p.0.iter().map(|p| p.key.as_str()).collect();
        assert!(keys.contains(&"bogus"), "{keys:?}");
        assert!(keys.contains(&"robot.urdff"), "{keys:?}");
        assert!(keys.contains(&"segments[0].radius"), "{keys:?}");
        assert!(keys.contains(&"segments[1].lnk"), "{keys:?}");
        let urdff = p.0.iter().find(|p| p.key == "robot.urdff").unwrap();
        assert!(urdff.reason.contains("`urdf`"), "{}", urdff.reason);
    }
}
