//! Reading a run folder's files for the figures: CSV tables of numbers and `summary.json`
//! fields. Anything missing or malformed becomes [`Fail::Skip`] with a message that names the
//! file (the figure is then listed as skipped, never drawn from invented data).

use super::Fail;
use crate::scenario::Scenario;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A CSV file of numbers; empty cells, `null` and other non-numbers read as NaN.
pub struct Table {
    /// Path relative to the run folder (for messages).
    pub name: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Reads `dir/name`. A missing file, a bad CSV or a file without rows is a skip.
    pub fn read(dir: &Path, name: &str) -> Result<Table, Fail> {
        let path = dir.join(name);
        if !path.is_file() {
            return Err(Fail::Skip(format!("{name} not found")));
        }
        let (header, rows) =
            crate::output::read_numbers(&path).map_err(|why| Fail::Skip(format!("{name} cannot be read: {why}")))?;
        if rows.is_empty() {
            return Err(Fail::Skip(format!("{name} has no rows")));
        }
        Ok(Table { name: name.to_string(), header, rows })
    }

    /// Index of column `column`, or a skip naming the file and the column.
    pub fn index(&self, column: &str) -> Result<usize, Fail> {
        self.header
            .iter()
            .position(|h| h == column)
            .ok_or_else(|| Fail::Skip(format!("{} has no column `{column}`", self.name)))
    }

    /// The values of the named columns, in order (NaN where a row is short).
    pub fn columns<const N: usize>(&self, names: [&str; N]) -> Result<[Vec<f64>; N], Fail> {
        let mut out: [Vec<f64>; N] = std::array::from_fn(|_| Vec::with_capacity(self.rows.len()));
        for (k, name) in names.iter().enumerate() {
            let c = self.index(name)?;
            out[k] = self.rows.iter().map(|r| r.get(c).copied().unwrap_or(f64::NAN)).collect();
        }
        Ok(out)
    }
}

/// Everything about a run folder the figures share.
pub struct Run {
    pub dir: PathBuf,
    /// `summary.json`, or why it could not be read.
    pub summary: Result<Value, String>,
    /// `scenario.toml` parsed, or why it could not be.
    pub scenario: Result<Scenario, String>,
}

impl Run {
    /// Reads the summary and the scenario of the run folder `dir` (neither is required).
    pub fn open(dir: &Path) -> Run {
        let summary = std::fs::read_to_string(dir.join("summary.json"))
            .map_err(|e| format!("summary.json cannot be read: {e}"))
            .and_then(|t| serde_json::from_str(&t).map_err(|e| format!("summary.json is not valid JSON: {e}")));
        let scenario = std::fs::read_to_string(dir.join("scenario.toml"))
            .map_err(|e| format!("scenario.toml cannot be read: {e}"))
            .and_then(|t| Scenario::parse("scenario.toml", &t).map_err(|e| format!("scenario.toml is invalid: {e}")));
        Run { dir: dir.to_path_buf(), summary, scenario }
    }

    /// The summary value at `path` (object keys), if the summary and the field exist.
    pub fn field(&self, path: &[&str]) -> Option<&Value> {
        let mut v = self.summary.as_ref().ok()?;
        for key in path {
            v = v.get(key)?;
        }
        Some(v)
    }

    /// The number at `path` in the summary, if any.
    pub fn number(&self, path: &[&str]) -> Option<f64> {
        self.field(path).and_then(Value::as_f64).filter(|v| v.is_finite())
    }

    /// A skip when the summary field `key` is present and `null` (the run did not measure it).
    pub fn measured(&self, key: &str) -> Result<(), Fail> {
        match self.field(&[key]) {
            Some(Value::Null) => {
                Err(Fail::Skip(format!("summary.json `{key}` is null: not measured (see the warnings)")))
            }
            _ => Ok(()),
        }
    }

    /// The run's table `name` (a skip when absent or bad).
    pub fn table(&self, name: &str) -> Result<Table, Fail> {
        Table::read(&self.dir, name)
    }

    /// The scenario, or a skip saying why there is none.
    pub fn scenario(&self) -> Result<&Scenario, Fail> {
        self.scenario.as_ref().map_err(|e| Fail::Skip(e.clone()))
    }

    /// Screw rotation frequency (Hz): the summary's, else the scenario's.
    pub fn screw_frequency(&self) -> Option<f64> {
        self.number(&["screw", "frequency_hz"]).or_else(|| {
            let info = self.scenario.as_ref().ok()?.extruder.as_ref()?;
            Some(info.screw_rpm / 60.0)
        })
    }

    /// Screw speed (rpm): the summary's, else the scenario's.
    pub fn screw_rpm(&self) -> Option<f64> {
        self.number(&["screw", "rpm"]).or_else(|| Some(self.scenario.as_ref().ok()?.extruder.as_ref()?.screw_rpm))
    }
}

/// Rows of `key` grouped by equal values (in order of first appearance), as row indices.
pub fn groups(key: &[f64]) -> Vec<(f64, Vec<usize>)> {
    let mut out: Vec<(f64, Vec<usize>)> = Vec::new();
    for (k, v) in key.iter().enumerate().filter(|(_, v)| v.is_finite()) {
        match out.iter_mut().find(|g| g.0 == *v) {
            Some(g) => g.1.push(k),
            None => out.push((*v, vec![k])),
        }
    }
    out
}

/// "s = 2.5 D" for a plane position in barrel diameters.
pub fn plane_name(s_d: f64) -> String {
    format!("s = {} D", crate::output::format_number((s_d * 1e6).round() / 1e6))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grouping_and_names() {
        let g = groups(&[3.0, 3.0, 4.0, f64::NAN, 3.0]);
        assert_eq!(g, vec![(3.0, vec![0, 1, 4]), (4.0, vec![2])]);
        assert_eq!(plane_name(4.0), "s = 4 D");
        assert_eq!(plane_name(2.5), "s = 2.5 D");
    }

    /// A missing file, a missing column and an empty table are skips with the file's name.
    #[test]
    fn table_failures_name_the_file() {
        let dir = std::env::temp_dir().join(format!("screwdem-fig-data-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let reason = |r: Result<Table, Fail>| match r {
            Err(Fail::Skip(s)) => s,
            _ => panic!("expected a skip"),
        };
        assert_eq!(reason(Table::read(&dir, "a.csv")), "a.csv not found");
        std::fs::write(dir.join("a.csv"), "x,y\n").unwrap();
        assert_eq!(reason(Table::read(&dir, "a.csv")), "a.csv has no rows");
        std::fs::write(dir.join("a.csv"), "x,y\n1,\n2,3\n").unwrap();
        let t = Table::read(&dir, "a.csv").unwrap();
        let [x, y] = t.columns(["x", "y"]).unwrap();
        assert_eq!(x, vec![1.0, 2.0]);
        assert!(y[0].is_nan() && y[1] == 3.0);
        assert!(matches!(t.columns(["z"]), Err(Fail::Skip(s)) if s == "a.csv has no column `z`"));
        std::fs::remove_dir_all(dir).unwrap();
    }
}
