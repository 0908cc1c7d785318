//! Scenario errors that point at the offending key in the file.

use std::fmt;
use std::ops::Range;

/// One segment of a key path: a table key or an array index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Seg {
    Key(String),
    Index(usize),
}

/// A dotted key path such as `contact[0].normal.k1`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct KeyPath(pub Vec<Seg>);

impl KeyPath {
    /// The empty path (the file as a whole).
    pub fn root() -> Self {
        Self(Vec::new())
    }

    /// This path extended by a key.
    pub fn key(&self, k: &str) -> Self {
        let mut p = self.clone();
        p.0.push(Seg::Key(k.to_string()));
        p
    }

    /// This path extended by an array index.
    pub fn index(&self, i: usize) -> Self {
        let mut p = self.clone();
        p.0.push(Seg::Index(i));
        p
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return write!(f, "(file)");
        }
        for (n, seg) in self.0.iter().enumerate() {
            match seg {
                Seg::Key(k) if n == 0 => write!(f, "{k}")?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(i) => write!(f, "[{i}]")?,
            }
        }
        Ok(())
    }
}

/// A scenario that cannot be used, with the place in the file and what would be valid.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// File name as given by the user.
    pub file: String,
    /// The text that was parsed (after `--set` overrides).
    pub source_text: String,
    /// Byte range of the offending key or value, when known.
    pub span: Option<Range<usize>>,
    /// The offending key, e.g. `contact[0].normal.restitution`.
    pub key: String,
    /// What is wrong and what would be valid.
    pub message: String,
}

impl ScenarioError {
    /// 1-based line and column of the span start.
    pub fn line_col(&self) -> Option<(usize, usize)> {
        let start = self.span.as_ref()?.start.min(self.source_text.len());
        let before = &self.source_text[..start];
        let line = before.matches('\n').count() + 1;
        let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Some((line, col))
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line_col() {
            Some((line, col)) => write!(f, "{}:{line}:{col}: `{}`: {}", self.file, self.key, self.message),
            None => write!(f, "{}: `{}`: {}", self.file, self.key, self.message),
        }
    }
}

impl std::error::Error for ScenarioError {}

/// Finds the byte span of `path` in the parsed document (the value, or the closest existing
/// parent when the key is absent).
pub fn span_of(doc: &toml_edit::Document<String>, path: &KeyPath) -> Option<Range<usize>> {
    let mut item = doc.as_item();
    let mut best = None;
    for seg in &path.0 {
        let next = match seg {
            Seg::Key(k) => match item {
                toml_edit::Item::Table(t) => t.get(k),
                toml_edit::Item::Value(toml_edit::Value::InlineTable(t)) => t.get(k).map(|_| &item[k.as_str()]),
                _ => None,
            },
            Seg::Index(i) => match item {
                toml_edit::Item::ArrayOfTables(a) => a.get(*i).map(|_| &item[*i]),
                toml_edit::Item::Value(toml_edit::Value::Array(a)) => a.get(*i).map(|_| &item[*i]),
                _ => None,
            },
        };
        match next {
            Some(n) => {
                item = n;
                if let Some(s) = item.span() {
                    best = Some(s);
                }
            }
            None => break,
        }
    }
    best
}
