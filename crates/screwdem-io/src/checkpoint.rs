//! Checkpoints: the whole state of a run, written atomically with a checksum; the last two are
//! kept, and a corrupt or truncated one falls back to the previous.
//!
//! File layout (little endian): the 12-byte magic (`SCRWDEMCKPT` and the format number, see
//! [`MAGIC`]), the payload length (u64), the payload's CRC-32 (u32), then the payload: a
//! [`Checkpoint`] in postcard encoding.
//!
//! The payload is serialised straight into the file from the running simulation's arrays
//! (borrowed by [`Snapshot`]), so writing a checkpoint needs neither a copy of the state nor its
//! encoded bytes in memory.

use crate::output::{CsvTable, write_atomic_with};
use screwdem::simulation::Snapshot;
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// Magic bytes; the last one is the format number, raised whenever the payload's layout or
/// meaning changes (formats up to 9 wrote it as an ASCII digit, later ones as the number itself;
/// format 12 saves each pair's history seen from its lower id instead of its lower slot, format
/// 13 no longer saves the particles' force and torque of the last step, which every step
/// recomputes before it uses them).
const MAGIC: &[u8; 12] = b"SCRWDEMCKPT\x0d";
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

/// Everything needed to continue a run exactly; the snapshot borrows the simulation's arrays
/// when written and owns them when read.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint<'a> {
    /// Version of the program that wrote it; a checkpoint resumes only with the same version.
    pub version: String,
    /// Scenario name given by the user and the text as run (after overrides).
    pub scenario_file: String,
    pub scenario_text: String,
    /// Planned total simulated time (s).
    pub duration: f64,
    pub threads: usize,
    pub snapshot: Snapshot<'a>,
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

/// Passes bytes on to `inner`, counting them and updating their CRC-32 on the way. Keeps the
/// first write error, which postcard reports only as a full buffer.
struct Checksummed<W> {
    inner: W,
    crc: crc32fast::Hasher,
    len: u64,
    error: Option<io::Error>,
}

impl<W: Write> Write for Checksummed<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(buf).inspect_err(|e| self.keep(e))?;
        self.crc.update(&buf[..n]);
        self.len += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush().inspect_err(|e| self.keep(e))
    }
}

impl<W> Checksummed<W> {
    fn keep(&mut self, e: &io::Error) {
        self.error.get_or_insert_with(|| io::Error::new(e.kind(), e.to_string()));
    }
}

/// Writes the file: the header with room for the payload's length and CRC, the payload streamed
/// behind it (buffered, so the CRC runs over whole buffers), then the length and CRC filled in.
fn encode_into(file: &mut File, c: &Checkpoint) -> io::Result<()> {
    let mut header = [0u8; 24];
    header[..12].copy_from_slice(MAGIC);
    file.write_all(&header)?;
    let (len, crc) = {
        let payload = Checksummed { inner: &mut *file, crc: crc32fast::Hasher::new(), len: 0, error: None };
        let mut out = BufWriter::with_capacity(1 << 20, payload);
        if let Err(e) = postcard::to_io(c, &mut out) {
            let kept = out.get_mut().error.take();
            return Err(kept.unwrap_or_else(|| io::Error::other(format!("checkpoint state does not serialise: {e}"))));
        }
        let payload = out.into_inner().map_err(|e| e.into_error())?;
        (payload.len, payload.crc.finalize())
    };
    file.seek(SeekFrom::Start(12))?;
    file.write_all(&len.to_le_bytes())?;
    file.write_all(&crc.to_le_bytes())
}

/// The format number of a header's last magic byte.
fn format_number(byte: u8) -> u32 {
    if byte.is_ascii_digit() { u32::from(byte - b'0') } else { u32::from(byte) }
}

/// Reads a checkpoint file's payload. A payload from another program version may not decode:
/// that is reported as unusable.
fn decode(bytes: &[u8]) -> Result<Checkpoint<'static>, String> {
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
    write_atomic_with(&path, |f| encode_into(f, c))
        .map_err(|source| CheckpointError::Write { path: path.clone(), source })?;
    for old in list(run_dir).into_iter().skip(KEEP) {
        let _ = std::fs::remove_file(old);
    }
    Ok(path)
}

/// The newest readable checkpoint, with a note for each newer one that had to be skipped.
pub fn load_latest(run_dir: &Path) -> Result<(Checkpoint<'static>, PathBuf, Vec<String>), CheckpointError> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{pellet, simulation, walton_laws};
    use glam::DVec3;
    use screwdem::simulation::Simulation;

    /// Two pellets pressed together and sliding, so the snapshot holds a contact history.
    fn sliding_pair() -> Simulation {
        let pellets = [(0.0, 0.01), (2.9e-3, -0.01)]
            .map(|(x, vy)| pellet(DVec3::new(x, 0.0, 0.0), DVec3::new(0.0, vy, 0.0), 1.5e-3, false));
        let mut sim = simulation(walton_laws(375.0, 0.3), Vec::new(), pellets);
        for _ in 0..20 {
            sim.step().unwrap();
        }
        assert!(!sim.saved_pairs().is_empty(), "the pellets touch");
        sim
    }

    fn checkpoint_of(sim: &Simulation) -> Checkpoint<'_> {
        Checkpoint {
            version: env!("CARGO_PKG_VERSION").into(),
            scenario_file: "pair.toml".into(),
            scenario_text: "version = 1".into(),
            duration: 1.0,
            threads: 1,
            snapshot: sim.snapshot(),
            driver: DriverState::default(),
        }
    }

    /// The streamed file is the header (magic, payload length, CRC-32) and the payload in
    /// postcard encoding, byte for byte; it reads back equal, and the read-back (owned)
    /// checkpoint encodes to the same bytes as the borrowed one.
    #[test]
    fn streamed_checkpoint_is_the_header_and_the_encoded_state() {
        let dir = std::env::temp_dir().join(format!("screwdem-ckpt-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let sim = sliding_pair();
        let written = checkpoint_of(&sim);
        let path = write(&dir, &written).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let payload = postcard::to_allocvec(&written).unwrap();
        assert_eq!(&bytes[..12], MAGIC);
        assert_eq!(bytes[12..20], (payload.len() as u64).to_le_bytes());
        assert_eq!(bytes[20..24], crc32fast::hash(&payload).to_le_bytes());
        assert!(bytes[24..] == payload[..], "payload differs from postcard's encoding");

        let (read, read_path, notes) = load_latest(&dir).unwrap();
        assert_eq!((read_path, notes.len()), (path, 0));
        assert_eq!(read, written);
        assert!(postcard::to_allocvec(&read).unwrap() == payload, "owned and borrowed encodings differ");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A device that refuses the bytes gives its own error, not a generic serialisation one.
    #[test]
    fn a_full_disk_reports_itself() {
        let Ok(mut full) = File::options().write(true).open("/dev/full") else { return };
        let sim = sliding_pair();
        let err = encode_into(&mut full, &checkpoint_of(&sim)).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::StorageFull, "{err}");
    }
}
