//! The wall-force stage on a saved state, one part at a time (docs/performance.md, round 30):
//! what a particle–wall entry costs, and how much of that is each wall's geometry.
//!
//! Reads the latest checkpoint of a run folder, lists the particle–wall entries as the
//! simulation's rebuild does (every pellet within the scenario's skin of a wall), carries the
//! saved histories over, and times, the variants taken in turn so that the machine's changes of
//! speed fall on all of them alike:
//! - `stage`: `wall_forces` as the step calls it (on one thread unless THREADS says otherwise);
//! - `geometry W`: only wall W's contact query for its entries (`Wall::contacts_at`), on one
//!   thread, without the law.
//!
//! Run with `cargo run --release -p screwdem-io --example wall_stage -- RUN_DIR [REPEATS]
//! [THREADS]`.

mod stage;

use screwdem::forces::wall_forces;
use screwdem::interactions::{IdOrder, WallContacts};
use screwdem::walls::WallPose;
use screwdem_io::run::on_pool;
use stage::{StageRun, stage_run};
use std::hint::black_box;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let StageRun { repeats, checkpoint: ckpt, path, mut sim } = stage_run("wall_stage")?;
    sim.time = ckpt.snapshot.time;
    let p = ckpt.snapshot.particles.into_owned();
    let saved = ckpt.snapshot.wall_contacts.into_owned();
    let poses: Vec<WallPose> = sim.wall_poses();
    let skin = sim.settings.skin;
    let mut entries: Vec<(u32, u16)> = Vec::new();
    for (s, (x, &radius)) in p.position.iter().zip(&p.radius).enumerate() {
        for (w, (wall, pose)) in sim.walls.iter().zip(&poses).enumerate() {
            let mut near = false;
            if pose.active {
                wall.contacts_at(pose, *x, radius, skin, |_| near = true);
            }
            if near {
                entries.push((s as u32, w as u16));
            }
        }
    }
    let mut start = WallContacts::default();
    start.rebuild(&entries, &p.id, &IdOrder::of(&p.id), &saved);
    println!(
        "{}: t = {:.3} s, {} pellets, {} entries, {} saved wall histories",
        path.display(),
        ckpt.snapshot.time,
        p.len(),
        entries.len(),
        saved.len()
    );
    let mut stage = Vec::new();
    let mut geometry: Vec<Vec<f64>> = vec![Vec::new(); sim.walls.len()];
    let mut touching = 0;
    // On a thread of the pool, as the run's loop ([`on_pool`]).
    on_pool(|| {
        for _ in 0..repeats {
            let mut contacts = start.clone();
            let t = Instant::now();
            wall_forces(&mut contacts, &p, &sim.walls, &poses, &sim.laws, sim.settings.dt, sim.heat.as_ref());
            stage.push(t.elapsed().as_secs_f64());
            touching = contacts.touching_count();
            for (w, seconds) in geometry.iter_mut().enumerate() {
                let (wall, pose) = (&sim.walls[w], &poses[w]);
                let t = Instant::now();
                let mut overlap = 0.0;
                for &(s, _) in entries.iter().filter(|e| e.1 as usize == w) {
                    let s = s as usize;
                    wall.contacts_at(pose, p.position[s], p.radius[s], 0.0, |c| overlap += c.overlap);
                }
                black_box(overlap);
                seconds.push(t.elapsed().as_secs_f64());
            }
        }
    });
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[v.len() / 2], v[0])
    };
    let (m, best) = median(&mut stage);
    let n = entries.len().max(1) as f64;
    println!(
        "        stage: {touching} features touching; median {:.0} ns per entry, fastest {:.0} ns",
        m / n * 1e9,
        best / n * 1e9
    );
    for (w, seconds) in geometry.iter_mut().enumerate() {
        let count = entries.iter().filter(|e| e.1 as usize == w).count().max(1) as f64;
        let (m, best) = median(seconds);
        println!(
            "{:>13}: {} entries; geometry median {:.0} ns per entry, fastest {:.0} ns",
            format!("geometry {}", sim.walls[w].name),
            count,
            m / count * 1e9,
            best / count * 1e9
        );
    }
    Ok(())
}
