//! `--set dotted.key=value` overrides, applied to the TOML text before validation so that an
//! overridden value is checked exactly like one written in the file.

use super::error::ScenarioError;
use toml_edit::{DocumentMut, Item, Value};

/// Applies each `key=value` (key dotted, array elements by index: `contact.0.normal.k1`) to
/// `text` and returns the new text. Values are TOML (`1e-5`, `"open"`, `[0, 1, 0]`); a value
/// that is not valid TOML is taken as a string.
pub fn apply_overrides(file: &str, text: &str, sets: &[String]) -> Result<String, ScenarioError> {
    if sets.is_empty() {
        return Ok(text.to_string());
    }
    let fail = |key: &str, message: String| ScenarioError {
        file: file.to_string(),
        source_text: text.to_string(),
        span: None,
        key: format!("--set {key}"),
        message,
    };
    let mut doc: DocumentMut =
        text.parse().map_err(|e: toml_edit::TomlError| fail("", format!("the file is not valid TOML: {e}")))?;
    for set in sets {
        let Some((key, raw_value)) = set.split_once('=') else {
            return Err(fail(set, "expected `dotted.key=value`, e.g. `time.duration=0.5`".into()));
        };
        let key = key.trim();
        let parts: Vec<&str> = key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(fail(key, "empty key segment; write keys like `time.dt` or `contact.0.normal.k1`".into()));
        }
        let value: Value = raw_value.trim().parse().unwrap_or_else(|_| Value::from(raw_value.trim()));
        let mut item: &mut Item = doc.as_item_mut();
        for (n, part) in parts.iter().enumerate() {
            let last = n + 1 == parts.len();
            if let Ok(index) = part.parse::<usize>() {
                let len = match &*item {
                    Item::ArrayOfTables(a) => a.len(),
                    Item::Value(Value::Array(a)) => a.len(),
                    _ => {
                        return Err(fail(
                            key,
                            format!("`{}` is not an array, so `{part}` cannot index it", parts[..n].join(".")),
                        ));
                    }
                };
                if index >= len {
                    return Err(fail(
                        key,
                        format!("index {index} is out of range: `{}` has {len} entries", parts[..n].join(".")),
                    ));
                }
                if last {
                    if item[index].is_table_like() {
                        return Err(fail(
                            key,
                            format!("`{key}` is a table; set one of its keys instead, e.g. `{key}.name=...`"),
                        ));
                    }
                    item[index] = Item::Value(value.clone());
                    break;
                }
                item = &mut item[index];
            } else {
                if !(item.is_table_like() || item.is_none()) {
                    return Err(fail(
                        key,
                        format!("`{}` is not a table, so it has no key `{part}`", parts[..n].join(".")),
                    ));
                }
                if last {
                    let existing = item.get(part);
                    if existing.is_some_and(|e| e.is_table() || e.is_array_of_tables()) {
                        return Err(fail(
                            key,
                            format!("`{key}` is a table; set one of its keys instead, e.g. `{key}.<key>=...`"),
                        ));
                    }
                    item[*part] = Item::Value(value.clone());
                    break;
                }
                if item.get(part).is_none() {
                    item[*part] = toml_edit::table();
                }
                item = &mut item[*part];
            }
        }
    }
    Ok(doc.to_string())
}
