//! Output files. Every file is written whole to a temporary name in the same folder, flushed
//! to disk and renamed into place, so a reader never sees a half-written file.

pub mod vtk;

use std::fs;
use std::io::{self, Write};
use std::path::Path;

/// Writes `bytes` to `path` atomically (temporary file, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, |f| f.write_all(bytes))
}

/// Writes `path` atomically with `fill`, which writes the contents into the (empty) temporary
/// file; the file is synced and renamed over `path` only when `fill` succeeds, so `path` holds
/// either its old contents or all of the new ones.
pub fn write_atomic_with(path: &Path, fill: impl FnOnce(&mut fs::File) -> io::Result<()>) -> io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "path has no file name"))?;
    let tmp = dir.join(format!(".{}.tmp", name.to_string_lossy()));
    {
        let mut f = fs::File::create(&tmp)?;
        if let Err(e) = fill(&mut f) {
            drop(f);
            let _ = fs::remove_file(&tmp);
            return Err(e);
        }
        f.sync_all()?;
    }
    fs::rename(&tmp, path)?;
    if let Ok(d) = fs::File::open(dir) {
        // Persist the rename itself; not all platforms allow syncing a directory.
        let _ = d.sync_all();
    }
    Ok(())
}

/// A CSV table kept in memory and written atomically.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CsvTable {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl CsvTable {
    /// An empty table with these column names.
    pub fn new(header: &[&str]) -> Self {
        Self { header: header.iter().map(|s| s.to_string()).collect(), rows: Vec::new() }
    }

    /// Appends a row (must have one value per column).
    pub fn push(&mut self, row: Vec<f64>) {
        debug_assert_eq!(row.len(), self.header.len());
        self.rows.push(row);
    }

    /// The rows.
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True without rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Writes the table to `path` atomically. Numbers are written with full precision
    /// (shortest representation that reads back to the same f64); whole numbers (counts, ids)
    /// without a decimal point.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.header).map_err(io::Error::other)?;
        for row in &self.rows {
            w.write_record(row.iter().map(|v| format_number(*v))).map_err(io::Error::other)?;
        }
        let bytes = w.into_inner().map_err(|e| io::Error::other(e.to_string()))?;
        write_atomic(path, &bytes)
    }
}

/// Reads a CSV file of numbers written by [`CsvTable::write`] (or by hand): the header and the
/// rows, cells trimmed; an empty or non-numeric cell reads as NaN. The error names the file.
pub fn read_numbers(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let err = |e: csv::Error| format!("{}: {e}", path.display());
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_path(path).map_err(err)?;
    let header: Vec<String> = reader.headers().map_err(err)?.iter().map(str::to_string).collect();
    let mut rows = Vec::new();
    for record in reader.records() {
        rows.push(record.map_err(err)?.iter().map(|v| v.parse::<f64>().unwrap_or(f64::NAN)).collect());
    }
    Ok((header, rows))
}

/// Shortest exact text of `v`; whole numbers below 2⁵³ without a fraction.
pub fn format_number(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 9.007_199_254_740_992e15 { format!("{}", v as i64) } else { format!("{v:?}") }
}
