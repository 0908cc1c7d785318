//! Checkpoints: the whole state of a run, written atomically with a checksum; the last two are
//! kept, and a corrupt or truncated one falls back to the previous.
//!
//! File layout (little endian): the 12-byte magic `SCRWDEMCKPT` and the format number (10), the payload length (u64), the
//! payload's CRC-32 (u32), then the payload: a [`Checkpoint`] in postcard encoding.

use crate::output::{CsvTable, write_atomic};
use screwdem::simulation::Snapshot;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Magic bytes; the last one is the format number, raised whenever the payload's layout changes
/// (formats up to 9 wrote it as an ASCII digit, later ones as the number itself).
const MAGIC: &[u8; 12] = b"SCRWDEMCKPT\x0b";
/// How many checkpoints are kept.
pub const KEEP: usize = 2;
/// Folder of the checkpoints inside a run's output folder.
pub const FOLDER: &str = "checkpoints";

/// The run driver's own state (output accumulators), saved with the simulation.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DriverState {
    pub stats: CsvTable,
    /// `walls.csv`: the load on every wall, one row per stats row.
    pub walls: CsvTable,
    pub trajectory: CsvTable,
    /// (time, relative file) of every ParaView frame written.
    pub frames: Vec<(f64, String)>,
    /// Particle-steps and wall time (s) spent before this checkpoint, for throughput figures.
    pub particle_steps: u64,
    pub wall_time: f64,
    /// Start of the run (seconds since the Unix epoch).
    pub started_unix: u64,
    /// Coordination samples of extruder runs, one per stats row: (time, histogram of
    /// pellet–pellet contacts, histogram of all contacts) over the monitored section.
    pub coordination: Vec<(f64, Vec<u32>, Vec<u32>)>,
    /// Accumulators of the extruder probes (empty otherwise).
    pub probes: crate::probes::ProbeState,
}

/// Everything needed to continue a run exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Version of the program that wrote it; a checkpoint resumes only with the same version.
    pub version: String,
    /// Scenario name given by the user and the text as run (after overrides).
    pub scenario_file: String,
    pub scenario_text: String,
    /// Planned total simulated time (s).
    pub duration: f64,
    pub threads: usize,
    pub snapshot: Snapshot,
    pub driver: DriverState,
}

/// Why no checkpoint could be read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("no checkpoint in {0}: the run has none to resume from")]
    None(PathBuf),
    #[error("no usable checkpoint in {dir}: {reasons}")]
    AllCorrupt { dir: PathBuf, reasons: String },
    #[error(
        "checkpoint {path} was written by screwdem {found}; this is screwdem {expected}: resume it with that version, or start the run again"
    )]
    Version { path: PathBuf, found: String, expected: String },
    #[error("cannot write checkpoint {path}: {source}")]
    Write { path: PathBuf, source: std::io::Error },
}

/// The file's bytes: the header, then the payload serialised straight after it (one buffer, so
/// the largest checkpoint costs its size once in memory, not twice).
fn encode(c: &Checkpoint) -> Vec<u8> {
    let mut header = Vec::with_capacity(24);
    header.extend_from_slice(MAGIC);
    header.resize(24, 0);
    let mut out = postcard::to_extend(c, header).expect("checkpoint state serialises");
    let payload_len = (out.len() - 24) as u64;
    let crc = crc32fast::hash(&out[24..]);
    out[12..20].copy_from_slice(&payload_len.to_le_bytes());
    out[20..24].copy_from_slice(&crc.to_le_bytes());
    out
}

/// The format number of a header's last magic byte.
fn format_number(byte: u8) -> u32 {
    if byte.is_ascii_digit() { u32::from(byte - b'0') } else { u32::from(byte) }
}

/// Reads a checkpoint file's payload. A payload from another program version may not decode:
/// that is reported as unusable.
fn decode(bytes: &[u8]) -> Result<Checkpoint, String> {
    if bytes.len() < 24 || bytes[..11] != MAGIC[..11] {
        return Err("not a screwdem checkpoint (bad header)".into());
    }
    if bytes[11] != MAGIC[11] {
        return Err(format!(
            "written in checkpoint format {} by another screwdem version; this one reads format {}",
            format_number(bytes[11]),
            format_number(MAGIC[11])
        ));
    }
    let len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes")) as usize;
    let crc = u32::from_le_bytes(bytes[20..24].try_into().expect("4 bytes"));
    let payload = &bytes[24..];
    if payload.len() != len {
        return Err(format!("truncated: {} of {len} payload bytes", payload.len()));
    }
    if crc32fast::hash(payload) != crc {
        return Err("checksum mismatch (corrupt)".into());
    }
    postcard::from_bytes(payload).map_err(|e| format!("unreadable payload: {e}"))
}

/// Checkpoint files in `run_dir`, newest first.
pub fn list(run_dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(run_dir.join(FOLDER))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "ckpt"))
        .collect();
    files.sort();
    files.reverse();
    files
}

/// Writes a checkpoint into `run_dir/checkpoints/` and keeps only the newest [`KEEP`].
pub fn write(run_dir: &Path, c: &Checkpoint) -> Result<PathBuf, CheckpointError> {
    let dir = run_dir.join(FOLDER);
    let path = dir.join(format!("step-{:012}.ckpt", c.snapshot.steps));
    std::fs::create_dir_all(&dir).map_err(|source| CheckpointError::Write { path: path.clone(), source })?;
    write_atomic(&path, &encode(c)).map_err(|source| CheckpointError::Write { path: path.clone(), source })?;
    for old in list(run_dir).into_iter().skip(KEEP) {
        let _ = std::fs::remove_file(old);
    }
    Ok(path)
}

/// The newest readable checkpoint, with a note for each newer one that had to be skipped.
pub fn load_latest(run_dir: &Path) -> Result<(Checkpoint, PathBuf, Vec<String>), CheckpointError> {
    let files = list(run_dir);
    if files.is_empty() {
        return Err(CheckpointError::None(run_dir.to_path_buf()));
    }
    let mut notes = Vec::new();
    for f in files {
        match std::fs::read(&f).map_err(|e| e.to_string()).and_then(|b| decode(&b)) {
            Ok(c) if c.version != env!("CARGO_PKG_VERSION") => {
                return Err(CheckpointError::Version {
                    path: f,
                    found: c.version,
                    expected: env!("CARGO_PKG_VERSION").into(),
                });
            }
            Ok(c) => return Ok((c, f, notes)),
            Err(why) => notes.push(format!("checkpoint {} is unusable ({why}); trying the previous one", f.display())),
        }
    }
    Err(CheckpointError::AllCorrupt { dir: run_dir.join(FOLDER), reasons: notes.join("; ") })
}
