//! Conservation laws of the whole step pipeline: momentum to round-off, and no energy created
//! by dissipative contact laws.
//!
//! Pair forces are equal and opposite and the pair torques are τ_i = −l_i·n × F_t,
//! τ_j = −l_j·n × F_t with l_i + l_j = |x_i − x_j|, so Σ F = 0 and Σ (x × F + τ) = 0 at every
//! step. Leapfrog then conserves P = Σ m·v and L = Σ (x × m·v + I·ω) exactly in exact arithmetic,
//! with x = x(t + Δt) and the half-step velocities v(t + Δt/2) stored after a step
//! (x(t+Δt) × v(t+Δt/2) = x(t) × v(t+Δt/2)).

use crate::common::*;
use screwdem::contact::ContactLaw;
use screwdem::domain::Domain;
use screwdem::particles::{NewParticle, Particles};
use screwdem::{DVec3, Settings, Simulation};

const K1: f64 = 1.0e5;
const RESTITUTION: f64 = 0.5;
const FRICTION: f64 = 0.3;
const R_MIN: f64 = 1.2e-3;
const R_MAX: f64 = 1.8e-3;

/// `side³` polydisperse spheres on a jittered cubic lattice of pitch `pitch` from `corner`,
/// random velocities in [−1, 1) m/s per component plus `drift`, spins up to 500 rad/s.
fn gas(
    rng: &mut SplitMix64,
    side: usize,
    pitch: f64,
    corner: DVec3,
    drift: impl Fn(DVec3) -> DVec3,
) -> Vec<NewParticle> {
    let jitter = 0.5 * (pitch - 2.0 * R_MAX);
    assert!(jitter > 0.0, "the lattice must not overlap");
    let mut spheres = Vec::new();
    for k in 0..side * side * side {
        let site = DVec3::new((k % side) as f64, ((k / side) % side) as f64, (k / (side * side)) as f64);
        let x = corner + (site + 0.5) * pitch + rng.vector(jitter);
        let mut s = sphere(x, rng.vector(1.0) + drift(x), rng.range(R_MIN, R_MAX));
        s.angular_velocity = rng.vector(500.0);
        spheres.push(s);
    }
    spheres
}

/// Σ m·|v|, the scale of momentum round-off.
fn momentum_scale(p: &Particles) -> f64 {
    p.mass.iter().zip(&p.velocity).map(|(m, v)| m * v.length()).sum()
}

/// Σ (|x × m·v| + I·|ω|), the scale of angular-momentum round-off.
fn angular_scale(p: &Particles) -> f64 {
    (0..p.len())
        .map(|k| {
            p.position[k].cross(p.mass[k] * p.velocity[k]).length() + p.inertia[k] * p.angular_velocity[k].length()
        })
        .sum()
}

fn kinetic_energy(sim: &Simulation) -> f64 {
    sim.particles.translational_kinetic_energy() + sim.particles.rotational_kinetic_energy()
}

/// Steps of Δt = t_c/50 for the lightest pair of the gas with the Walton–Braun law.
fn time_step() -> f64 {
    let m_eff = 0.5 * mass(R_MIN);
    let k2 = K1 / (RESTITUTION * RESTITUTION);
    0.5 * std::f64::consts::PI * ((m_eff / K1).sqrt() + (m_eff / k2).sqrt()) / 50.0
}

/// 343 frictional (Walton–Braun + Walton, μ = 0.3) spheres colliding in a fully periodic box at
/// packing fraction ≈ 0.14, through periodic faces and re-sorts, for 6,000 steps: Σ m·v stays
/// at its initial value to 1e-12 of Σ m·|v|.
#[test]
fn linear_momentum_is_conserved_in_a_periodic_box() {
    let mut rng = SplitMix64(7);
    let (side, pitch) = (7, 4.4e-3);
    let edge = side as f64 * pitch;
    let spheres = gas(&mut rng, side, pitch, DVec3::ZERO, |_| DVec3::new(0.3, -0.2, 0.1));
    let domain = Domain { bounds: Some((DVec3::ZERO, DVec3::splat(edge))), periodic: [true; 3] };
    let mut s = settings(time_step(), 0.2 * R_MAX, domain);
    s.resort_every = 5;
    let mut sim = simulation(s, walton_law(K1, RESTITUTION, FRICTION), vec![], &spheres);
    let p0 = sim.particles.linear_momentum();
    let scale = momentum_scale(&sim.particles);
    let mut worst: f64 = 0.0;
    let mut contacts = 0;
    for step in 0..6000 {
        sim.step().expect("stable step");
        contacts += sim.contact_counts().0;
        if step % 50 == 0 {
            worst = worst.max((sim.particles.linear_momentum() - p0).length() / scale);
        }
    }
    worst = worst.max((sim.particles.linear_momentum() - p0).length() / scale);
    eprintln!("periodic box: {contacts} pair-contact steps, worst |ΔP|/Σm|v| = {worst:.2e}");
    assert!(contacts > 1000, "the gas must collide ({contacts} pair-contact steps)");
    assert_eq!(sim.counts.lost, 0);
    assert!(worst < 1e-12, "linear momentum drifted by {worst:e} of Σ m|v|");
}

/// A dense (packing fraction ≈ 0.3) frictional gas with net spin, in free space (no bounds, no
/// walls, no gravity: the periodic box breaks rotational symmetry), 4,000 steps of collisions
/// while it expands: L = Σ (x × m·v + I·ω) about the origin (away from the cloud) stays at its
/// initial value to 1e-12 of Σ (|x × m·v| + I·|ω|), and P to 1e-12 of Σ m·|v|.
#[test]
fn angular_momentum_is_conserved_in_free_space() {
    let mut rng = SplitMix64(11);
    let (side, pitch) = (7, 3.7e-3);
    let corner = DVec3::new(0.01, 0.02, -0.015);
    let centre = corner + DVec3::splat(0.5 * side as f64 * pitch);
    let spin = DVec3::new(0.0, 0.0, 300.0);
    let spheres = gas(&mut rng, side, pitch, corner, |x| spin.cross(x - centre));
    let mut s = settings(time_step(), 0.2 * R_MAX, Domain::default());
    s.resort_every = 5;
    let mut sim = simulation(s, walton_law(K1, RESTITUTION, FRICTION), vec![], &spheres);
    let l0 = sim.particles.angular_momentum();
    let p0 = sim.particles.linear_momentum();
    let (l_scale, p_scale) = (angular_scale(&sim.particles), momentum_scale(&sim.particles));
    let (mut worst_l, mut worst_p): (f64, f64) = (0.0, 0.0);
    let mut contacts = 0;
    for _ in 0..4000 {
        sim.step().expect("stable step");
        contacts += sim.contact_counts().0;
        worst_l = worst_l.max((sim.particles.angular_momentum() - l0).length() / l_scale);
        worst_p = worst_p.max((sim.particles.linear_momentum() - p0).length() / p_scale);
    }
    eprintln!("free gas: {contacts} pair-contact steps, worst |ΔL| {worst_l:.2e}, |ΔP| {worst_p:.2e}");
    assert!(contacts > 1000, "the gas must collide ({contacts} pair-contact steps)");
    assert!(worst_l < 1e-12, "angular momentum drifted by {worst_l:e} of its scale");
    assert!(worst_p < 1e-12, "linear momentum drifted by {worst_p:e} of its scale");
}

/// A dilute (packing fraction ≈ 0.05) periodic gas of 343 frictional spheres cooling by
/// collisions: the kinetic energy Σ (½m·v² + ½I·ω²), sampled after every step that had no
/// touching pair (so the half-step velocities are free-flight velocities), never increases
/// (to 1e-12 relative), and falls overall. Walton–Braun + Walton, and linear spring–dashpot +
/// history spring (e = 0.5).
#[test]
fn kinetic_energy_never_increases_with_dissipative_laws() {
    let m_eff = 0.5 * mass(1.5e-3);
    let laws: [(&str, ContactLaw); 2] = [
        ("walton", walton_law(K1, RESTITUTION, FRICTION)),
        ("hooke/history", hooke_history_law(K1, m_eff, RESTITUTION, FRICTION)),
    ];
    for (name, law) in laws {
        let mut rng = SplitMix64(23);
        let (side, pitch) = (7, 6.3e-3);
        let edge = side as f64 * pitch;
        let spheres = gas(&mut rng, side, pitch, DVec3::ZERO, |_| DVec3::ZERO);
        let domain = Domain { bounds: Some((DVec3::ZERO, DVec3::splat(edge))), periodic: [true; 3] };
        let mut s = settings(time_step(), 0.2 * R_MAX, domain);
        s.resort_every = 5;
        let mut sim = simulation(s, law, vec![], &spheres);
        let e0 = kinetic_energy(&sim);
        let mut last = e0;
        let (mut samples, mut decreases) = (0, 0);
        let mut worst_rise: f64 = 0.0;
        for _ in 0..40_000 {
            sim.step().expect("stable step");
            if sim.contact_counts().0 > 0 {
                continue;
            }
            let e = kinetic_energy(&sim);
            worst_rise = worst_rise.max((e - last) / e0);
            if e < last {
                decreases += 1;
            }
            samples += 1;
            last = e;
        }
        eprintln!(
            "{name}: {samples} contact-free samples, {decreases} decreases, E_end/E0 = {:.3}, rise {worst_rise:.2e}",
            last / e0
        );
        assert!(samples > 1000 && decreases > 50, "{name}: too few samples ({samples}) or collisions ({decreases})");
        assert!(last < 0.9 * e0, "{name}: the gas must cool (E/E0 = {})", last / e0);
        assert!(worst_rise <= 1e-12, "{name}: kinetic energy rose by {worst_rise:e} of E0 between free flights");
    }
}

/// The load on a wall is what its contacts exert: the force −ΣF and the torque about the wall's
/// origin Σ (x_c − o) × (−F) with each force applied at its contact point x_c = x − l·n,
/// l = R − α/2. Spinning, sliding spheres of several sizes pressed onto the floor y = 0 at
/// various places, one step; each contact's force is read back from the simulation.
#[test]
fn wall_load_is_the_moment_of_the_contact_forces() {
    let mut rng = SplitMix64(11);
    let spheres: Vec<NewParticle> = (0..12)
        .map(|k| {
            let radius = rng.range(R_MIN, R_MAX);
            let x = DVec3::new(rng.range(-0.05, 0.05), radius * rng.range(0.97, 0.995), rng.range(-0.05, 0.05));
            let mut s = sphere(x, rng.vector(0.5) + DVec3::new(0.0, -0.1 * k as f64, 0.0), radius);
            s.angular_velocity = rng.vector(200.0);
            s
        })
        .collect();
    let law = walton_law(K1, RESTITUTION, FRICTION);
    let mut sim = simulation(settings(time_step(), 1e-3, Domain::default()), law, vec![floor()], &spheres);
    let before = sim.particles.position.clone();
    let radius = sim.particles.radius.clone();
    sim.step().expect("step");
    let (mut force, mut torque, mut scale, mut contacts) = (DVec3::ZERO, DVec3::ZERO, 0.0, 0);
    for (s, f) in sim.wall_forces_on_particles(0) {
        let x = before[s];
        let overlap = radius[s] - x.y;
        let point = x - (radius[s] - 0.5 * overlap) * DVec3::Y;
        force -= f;
        torque += point.cross(-f);
        scale += point.length() * f.length();
        contacts += 1;
    }
    assert_eq!(contacts, spheres.len(), "every sphere touches the floor");
    let load = sim.wall_loads()[0];
    assert!((load.force - force).length() <= 1e-14 * force.length(), "force {:?} vs {force:?}", load.force);
    assert!((load.torque - torque).length() <= 1e-12 * scale, "torque {:?} vs {torque:?}", load.torque);
    assert!(torque.length() > 1e-3 * scale, "the torques do not cancel: the test has something to check");
}

/// The force a particle reports for the last step (`Simulation::last_force`, what the outputs
/// write) is the one the step integrated: m·(v_new − v_old)/Δt for every pellet of a dense,
/// spinning gas falling onto a floor under gravity (pair and wall contacts, the weight), to
/// 1e-9 of the largest force plus the weight's round-off. It is zero before the first step and
/// after a restore until the next step, since forces are recomputed, not saved; a restored run
/// then reports what the uninterrupted one does, bit for bit.
#[test]
fn the_last_force_is_the_one_each_step_integrated() {
    let mut rng = SplitMix64(5);
    let (side, pitch) = (5, 3.7e-3);
    let spheres: Vec<NewParticle> = gas(&mut rng, side, pitch, DVec3::ZERO, |_| DVec3::new(0.0, -0.5, 0.0));
    let mut s = settings(time_step(), 0.2 * R_MAX, Domain::default());
    s.gravity = DVec3::new(0.0, -9.81, 0.0);
    let law = walton_law(K1, RESTITUTION, FRICTION);
    let build = |s: &Settings| simulation(*s, law, vec![floor()], &spheres);
    let mut sim = build(&s);
    let n = sim.particles.len();
    assert!((0..n).all(|k| sim.last_force(k) == DVec3::ZERO), "no step yet, no force");
    let dt = s.dt;
    let (mut pair_steps, mut wall_steps, mut worst) = (0, 0, 0.0f64);
    for step in 0..3000 {
        let before = sim.particles.velocity.clone();
        sim.step().expect("stable step");
        let (pairs, walls) = sim.contact_counts();
        pair_steps += usize::from(pairs > 0);
        wall_steps += usize::from(walls > 0);
        let p = &sim.particles;
        let largest = (0..n).map(|k| sim.last_force(k).length()).fold(0.0, f64::max);
        for (k, v_old) in before.iter().enumerate() {
            let integrated = p.mass[k] * (p.velocity[k] - *v_old) / dt;
            let error = (integrated - sim.last_force(k)).length();
            worst = worst.max(error / largest);
            assert!(
                error <= 1e-9 * largest + 1e-12 * p.mass[k] * 9.81,
                "step {step}, slot {k}: integrated {integrated} against reported {}",
                sim.last_force(k)
            );
        }
    }
    eprintln!("last force: {pair_steps} steps with pair contacts, {wall_steps} with wall contacts, worst {worst:.1e}");
    assert!(pair_steps > 100 && wall_steps > 100, "the gas must collide and reach the floor");

    let mut restored = build(&s);
    restored.restore(sim.snapshot());
    assert!((0..n).all(|k| restored.last_force(k) == DVec3::ZERO), "forces are not saved");
    sim.step().expect("stable step");
    restored.step().expect("stable step");
    for k in 0..n {
        assert_eq!(restored.last_force(k), sim.last_force(k), "slot {k} after the restored step");
    }
}
