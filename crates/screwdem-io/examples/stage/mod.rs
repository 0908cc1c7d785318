//! What the stage examples (`pair_stage`, `wall_stage`) share: their command line
//! `RUN_DIR [REPEATS] [THREADS]`, the thread pool, and the run's latest checkpoint with the
//! simulation its scenario builds (empty: the examples take the state from the checkpoint).
//! `heat_interval` takes only the loading ([`load`]).

use screwdem::simulation::Simulation;
use screwdem_io::checkpoint::{self, Checkpoint};
use screwdem_io::scenario::Scenario;
use std::path::{Path, PathBuf};

/// A stage example's inputs.
pub struct StageRun {
    /// Evaluations of each variant (30 unless given).
    pub repeats: usize,
    /// The checkpoint read, and its file.
    pub checkpoint: Checkpoint<'static>,
    pub path: PathBuf,
    /// The scenario's simulation, without particles.
    pub sim: Simulation,
}

/// Reads the command line of example `name`, sets up the thread pool (one thread unless
/// THREADS says otherwise) and loads the run's latest checkpoint.
pub fn stage_run(name: &str) -> Result<StageRun, Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().ok_or(format!("usage: {name} RUN_DIR [REPEATS] [THREADS]"))?);
    let repeats: usize = args.next().map(|r| r.parse()).transpose()?.unwrap_or(30);
    if repeats == 0 {
        return Err("REPEATS must be at least 1".into());
    }
    let threads: usize = args.next().map(|t| t.parse()).transpose()?.unwrap_or(1);
    rayon::ThreadPoolBuilder::new().num_threads(threads).build_global()?;
    let (checkpoint, path, scenario) = load(&dir)?;
    let sim = scenario.build_empty()?;
    Ok(StageRun { repeats, checkpoint, path, sim })
}

/// The latest checkpoint of run folder `dir`, its file, and the scenario saved in it.
pub fn load(dir: &Path) -> Result<(Checkpoint<'static>, PathBuf, Scenario), Box<dyn std::error::Error>> {
    let (checkpoint, path, _) = checkpoint::load_latest(dir)?;
    let scenario = Scenario::parse(&checkpoint.scenario_file, &checkpoint.scenario_text)?;
    Ok((checkpoint, path, scenario))
}
