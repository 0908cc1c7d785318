//! Heat conducted every step against every few steps, from one saved state (docs/performance.md,
//! round 31): how far the temperatures move apart, and what each interval costs.
//!
//! Reads the latest checkpoint of a run folder whose scenario conducts heat, makes one
//! simulation per interval (in steps; the first is the reference), and advances them all by
//! STEPS steps, in turns of 100 steps so that the machine's changes of speed fall on all alike.
//! Heat does not act on the motion, so every variant's positions must stay those of the
//! reference bit for bit (checked). Printed per interval: the loop's particle-steps per second
//! and its stages, the mean temperature rise T − T₀ over the pellets present both at the start
//! and at the end, its difference from the reference's, and the root-mean-square of the pellets'
//! differences relative to the rms rise.
//!
//! Run with `cargo run --release -p screwdem-io --example heat_interval -- RUN_DIR STEPS
//! [THREADS] [INTERVALS]` (INTERVALS comma-separated, default 1,10,20,50).

// Only the checkpoint loading: this example reads a command line of its own.
#[allow(dead_code)]
mod stage;

use screwdem::particles::ParticleId;
use screwdem::simulation::{Simulation, StepError};
use screwdem_io::run::on_pool;
use std::collections::HashMap;
use std::num::NonZeroU64;
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let usage = "usage: heat_interval RUN_DIR STEPS [THREADS] [INTERVALS]";
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().ok_or(usage)?);
    let steps: u64 = args.next().ok_or(usage)?.parse()?;
    let threads: usize = args.next().map(|t| t.parse()).transpose()?.unwrap_or(1);
    let intervals: Vec<NonZeroU64> = args
        .next()
        .unwrap_or_else(|| "1,10,20,50".into())
        .split(',')
        .map(|k| k.trim().parse())
        .collect::<Result<_, _>>()?;
    rayon::ThreadPoolBuilder::new().num_threads(threads).build_global()?;

    let (checkpoint, path, scenario) = stage::load(&dir)?;
    let start: HashMap<ParticleId, f64> = {
        let p = &checkpoint.snapshot.particles;
        p.id.iter().copied().zip(p.temperature.iter().copied()).collect()
    };
    let mut variants: Vec<(NonZeroU64, Simulation, f64)> = Vec::new();
    for &interval in &intervals {
        let mut sim = scenario.build_empty()?;
        sim.restore(checkpoint.snapshot.clone());
        let heat = sim.heat.as_mut().ok_or("the run's scenario conducts no heat ([heat] table)")?;
        heat.interval = interval;
        variants.push((interval, sim, 0.0));
    }
    println!(
        "{}: t = {:.3} s, {} pellets, {steps} steps on {threads} thread(s)",
        path.display(),
        checkpoint.snapshot.time,
        checkpoint.snapshot.particles.len()
    );
    let mut done = 0;
    let mut particle_steps = 0.0;
    // On a thread of the pool, as the run's loop ([`on_pool`]).
    on_pool(|| -> Result<(), StepError> {
        while done < steps {
            let turn = (steps - done).min(100);
            for (_, sim, seconds) in &mut variants {
                let t = Instant::now();
                for _ in 0..turn {
                    sim.step()?;
                }
                *seconds += t.elapsed().as_secs_f64();
            }
            particle_steps += (turn * variants[0].1.particles.len() as u64) as f64;
            done += turn;
        }
        Ok(())
    })?;

    let reference = &variants[0].1;
    // Pellets inserted during the segment have no starting temperature here: left out.
    let rise = |sim: &Simulation| -> Vec<f64> {
        let p = &sim.particles;
        p.id.iter().zip(&p.temperature).filter_map(|(id, t)| start.get(id).map(|t0| t - t0)).collect()
    };
    let reference_rise = rise(reference);
    let n = reference_rise.len().max(1) as f64;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n;
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
    let (reference_mean, reference_rms) = (mean(&reference_rise), rms(&reference_rise));
    for (interval, sim, seconds) in &variants {
        if sim.particles.position != reference.particles.position {
            return Err(format!("interval {interval}: the positions left the reference's").into());
        }
        let r = rise(sim);
        let difference: Vec<f64> = r.iter().zip(&reference_rise).map(|(a, b)| a - b).collect();
        let (s, s0) = (&sim.timers, &checkpoint.snapshot.timers);
        println!(
            "interval {interval:>3}: {:.3e} particle-steps/s (pair {:.2} s, walls {:.2} s, integrate {:.2} s, neighbours {:.2} s); mean rise {:.6e} K ({:+.3e} of the reference's); pellets' rms difference {:.3e} of the rms rise {:.3e} K",
            particle_steps / seconds,
            s.pair_forces - s0.pair_forces,
            s.wall_forces - s0.wall_forces,
            s.integrate - s0.integrate,
            s.neighbours - s0.neighbours,
            mean(&r),
            mean(&r) / reference_mean - 1.0,
            rms(&difference) / reference_rms,
            reference_rms,
        );
    }
    Ok(())
}
