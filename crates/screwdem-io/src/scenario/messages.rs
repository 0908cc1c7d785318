//! Error-message helpers: edit-distance hints, plain wording of serde's messages, and the
//! dotted key of a byte offset in the document.

use super::error::KeyPath;

/// Edit distance, for "did you mean" hints.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(row[j + 1] + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// " (did you mean `x`?)" when some candidate is close to `word`.
pub fn did_you_mean<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    candidates
        .into_iter()
        .map(|c| (edit_distance(word, c), c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 3))
        .min()
        .map_or(String::new(), |(_, c)| format!(" (did you mean `{c}`?)"))
}

/// Rewords serde's messages for people who write files, not Rust.
pub(super) fn improve_serde_message(message: &str) -> String {
    if let Some(rest) = message.strip_prefix("unknown field `")
        && let Some((field, expected)) = rest.split_once("`, expected ")
    {
        let candidates: Vec<&str> =
            expected.split('`').filter(|s| !s.trim().is_empty() && !s.contains(',') && !s.contains(" or ")).collect();
        let hint = did_you_mean(field, candidates.iter().copied());
        return format!("unknown key `{field}`{hint}; valid keys here: {}", expected.replace("one of ", ""));
    }
    if let Some(rest) = message.strip_prefix("unknown variant `")
        && let Some((variant, expected)) = rest.split_once("`, expected ")
    {
        let candidates: Vec<&str> =
            expected.split('`').filter(|s| !s.trim().is_empty() && !s.contains(',') && !s.contains(" or ")).collect();
        let hint = did_you_mean(variant, candidates.iter().copied());
        return format!("unknown model `{variant}`{hint}; valid: {}", expected.replace("one of ", ""));
    }
    let mut m = message.to_string();
    // "expected struct RawPlane" names a Rust type: say what to write instead.
    while let Some(k) = m.find("expected struct Raw") {
        let end = m[k + 16..].find(|c: char| !c.is_alphanumeric()).map_or(m.len(), |e| k + 16 + e);
        m.replace_range(k..end, "expected a table { ... } (see docs/scenario.md)");
    }
    for (rust, plain) in [
        ("expected usize", "expected a whole number ≥ 0"),
        ("expected u64", "expected a whole number ≥ 0"),
        ("expected u32", "expected a whole number ≥ 0"),
        ("expected i64", "expected a whole number"),
        ("expected f64", "expected a number"),
        ("expected a boolean", "expected true or false"),
    ] {
        m = m.replace(rust, plain);
    }
    m
}

/// The dotted key (with array indices) of the innermost key or value of the document that
/// contains byte `span.start`; a "missing field" message adds the missing key to it.
pub(super) fn key_at(text: &str, span: Option<std::ops::Range<usize>>, message: &str) -> String {
    let missing = message.strip_prefix("missing field `").and_then(|r| r.split('`').next()).map(str::to_string);
    let Some(span) = span else { return "(file)".into() };
    let Ok(doc) = toml_edit::Document::parse(text.to_string()) else {
        // Not TOML at all (a syntax error): name the key on the error's line.
        return key_on_line(text, span.start);
    };
    let mut best = None;
    innermost(doc.as_item(), &KeyPath::root(), span.start, &mut best);
    let mut path = best.unwrap_or_default();
    if let Some(m) = missing {
        path = path.key(&m);
    }
    if path.0.is_empty() { "(file)".into() } else { path.to_string() }
}

/// For text that does not parse: `table.key` from the nearest header above `offset` and the key
/// written on its line.
fn key_on_line(text: &str, offset: usize) -> String {
    let start = offset.min(text.len());
    let line_start = text[..start].rfind('\n').map_or(0, |k| k + 1);
    let line_end = text[start..].find('\n').map_or(text.len(), |k| start + k);
    let line = text[line_start..line_end].trim();
    let header =
        |l: &str| l.split('#').next().unwrap_or("").trim().trim_matches(|c| c == '[' || c == ']').trim().to_string();
    let table = text[..line_start].lines().rev().map(str::trim).find(|l| l.starts_with('[')).map(header);
    if line.starts_with('[') {
        return header(line);
    }
    let key = line.split('=').next().unwrap_or("").trim().to_string();
    match (table, key.is_empty()) {
        (Some(t), false) => format!("{t}.{key}"),
        (Some(t), true) => t,
        (None, false) => key,
        (None, true) => "(file)".into(),
    }
}

/// Records in `best` the deepest path whose key or value span contains `offset`.
fn innermost(item: &toml_edit::Item, path: &KeyPath, offset: usize, best: &mut Option<KeyPath>) {
    let contains =
        |r: Option<std::ops::Range<usize>>| r.is_some_and(|r| r.start <= offset && offset < r.end.max(r.start + 1));
    match item {
        toml_edit::Item::Table(t) => {
            if contains(t.span()) {
                *best = Some(path.clone());
            }
            for (k, v) in t.iter() {
                let child = path.key(k);
                if contains(t.key(k).and_then(|key| key.span())) {
                    *best = Some(child.clone());
                }
                innermost(v, &child, offset, best);
            }
        }
        toml_edit::Item::ArrayOfTables(a) => {
            for (n, t) in a.iter().enumerate() {
                innermost(&toml_edit::Item::Table(t.clone()), &path.index(n), offset, best);
            }
        }
        toml_edit::Item::Value(v) => innermost_value(v, path, offset, best),
        toml_edit::Item::None => {}
    }
}

fn innermost_value(v: &toml_edit::Value, path: &KeyPath, offset: usize, best: &mut Option<KeyPath>) {
    let contains =
        |r: Option<std::ops::Range<usize>>| r.is_some_and(|r| r.start <= offset && offset < r.end.max(r.start + 1));
    if contains(v.span()) {
        *best = Some(path.clone());
    }
    match v {
        toml_edit::Value::InlineTable(t) => {
            for (k, child) in t.iter() {
                let p = path.key(k);
                if contains(t.key(k).and_then(|key| key.span())) {
                    *best = Some(p.clone());
                }
                innermost_value(child, &p, offset, best);
            }
        }
        toml_edit::Value::Array(a) => {
            for (n, child) in a.iter().enumerate() {
                innermost_value(child, &path.index(n), offset, best);
            }
        }
        _ => {}
    }
}
