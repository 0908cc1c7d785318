//! Janssen's silo (in the quick suite; the full suite adds a tube twice as wide): the load on
//! the floor of a tube of pellets saturates with the fill, as the wall friction carries the rest
//! of the weight.
//!
//! Janssen (1895): in a column of diameter D with wall friction μ_w and a constant ratio K of
//! horizontal to vertical stress, the vertical stress saturates with depth, and the floor
//! carries the apparent mass M_app = M_sat·(1 − exp(−M/M_sat)) of a fill M, with
//! M_sat = ρ_b·π·D³/(16·μ_w·K) (ρ_b the bulk density). The assumption is that the wall friction
//! is fully mobilised upward, which the scenario seeks by lowering the floor slowly: the
//! column slides down the tube, as in the moving-wall experiments of Bertho et al. (2003). How
//! fully it is mobilised is measured (the tube's −F_y/ΣN from `walls.csv`).

use super::*;

const JANSSEN: &str = include_str!("../../../../scenarios/validation/janssen.toml");
/// Pellet–steel friction of the scenario.
const WALL_FRICTION: f64 = 0.28;
/// Pellet–pellet friction of the scenario.
const PELLET_FRICTION: f64 = 0.29;

/// A tube of the check: its inner radius, the pellets of its three fills and their seeds.
struct Tube {
    /// Case-name prefix.
    name: &'static str,
    /// Inner radius (m).
    radius: f64,
    fills: [usize; 3],
    /// Each fill is poured with these seeds and the figures averaged.
    seeds: &'static [u64],
    /// Overrides of the scenario's geometry and timing for this tube (none: the scenario's own).
    geometry: &'static [&'static str],
    /// When the floor is lowered at 1 mm/s (s): the scenario's wall `translation`.
    lowered: (f64, f64),
    /// The settled pour before the floor moves (s).
    poured: (f64, f64),
    /// The column sliding steadily down the tube with the floor (s): the Janssen measurement.
    sliding: (f64, f64),
    /// From when the floor has stopped again (s); to the end of the run.
    at_rest: f64,
}

/// The scenario's tube, 8 pellet diameters wide: one random packing of a few hundred pellets
/// scatters its floor load by about ±6 %, hence two seeds.
const NARROW: Tube = Tube {
    name: "janssen",
    radius: 0.012,
    fills: [500, 1000, 2000],
    seeds: &[13, 14],
    geometry: &[],
    lowered: (0.8, 1.3),
    poured: (0.7, 0.8),
    sliding: (1.0, 1.3),
    at_rest: 1.35,
};

/// Twice as wide (16 d), with 8× the pellets, so that every fill has the narrow tube's H/D
/// (full suite only): whether K depends on the tube's width in pellets. Taller, so that the
/// largest fill pours loosely (its pellets fall up to 0.62 m). The floor is lowered twice as
/// far (1 mm): with 0.5 mm the largest fill's load was still falling 0.2 s after the floor
/// started (0.262 at 1.0 s, 0.231 from 1.15 s), its taller column taking longer to slide.
const WIDE: Tube = Tube {
    name: "janssen-wide",
    radius: 0.024,
    fills: [4000, 8000, 16000],
    seeds: &[13],
    geometry: &[
        "domain.min=[-0.03, -0.01, -0.03]",
        "domain.max=[0.03, 0.70, 0.03]",
        "wall.0.cylinder={ center = [0.0, 0.0, 0.0], axis = [0.0, 1.0, 0.0], radius = 0.024, start = -0.005, end = 0.66, side = \"inside\" }",
        "wall.1.polygon.vertices=[[-0.025, 0.0, -0.025], [0.025, 0.0, -0.025], [0.025, 0.0, 0.025], [-0.025, 0.0, 0.025]]",
        "particles.0.pour.region={ cylinder = { center = [0.0, 0.0, 0.0], axis = [0.0, 1.0, 0.0], radius = 0.0224, start = 0.0016, end = 0.62 } }",
        "wall.1.translation={ velocity = [0.0, -1.0e-3, 0.0], from = 0.8, until = 1.8 }",
        "time.duration=2.1",
    ],
    lowered: (0.8, 1.8),
    poured: (0.7, 0.8),
    sliding: (1.3, 1.8),
    at_rest: 1.85,
};
/// Janssen's apparent mass on the floor, M_app = M_sat·(1 − exp(−M/M_sat)) (any mass unit).
pub(super) fn janssen_apparent_mass(mass: f64, saturation: f64) -> f64 {
    saturation * -(-mass / saturation).exp_m1()
}

/// The saturation mass M_sat that fits Janssen's law to `points` (fill M, apparent mass
/// M_app), minimising Σ (J(M)/M_app − 1)²: a scan of ln M_sat over 10⁻²…10³ × the largest fill,
/// refined by golden-section search between the best scan point's neighbours.
pub(super) fn fit_janssen(points: &[(f64, f64)]) -> Option<f64> {
    let largest = points.iter().map(|p| p.0).fold(0.0, f64::max);
    if points.is_empty() || largest <= 0.0 || points.iter().any(|p| p.1 <= 0.0) {
        return None;
    }
    let cost = |ln_sat: f64| -> f64 {
        let sat = ln_sat.exp();
        points.iter().map(|&(m, app)| (janssen_apparent_mass(m, sat) / app - 1.0).powi(2)).sum()
    };
    let (lo, hi) = ((1e-2 * largest).ln(), (1e3 * largest).ln());
    const SCAN: usize = 400;
    let at = |k: usize| lo + (hi - lo) * k as f64 / SCAN as f64;
    let best = (0..=SCAN).min_by(|&a, &b| cost(at(a)).total_cmp(&cost(at(b))))?;
    let (mut a, mut b) = (at(best.saturating_sub(1)), at((best + 1).min(SCAN)));
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let (c, d) = (b - ratio * (b - a), a + ratio * (b - a));
        if cost(c) < cost(d) {
            b = d;
        } else {
            a = c;
        }
    }
    Some((0.5 * (a + b)).exp())
}

/// One run's figures: fill mass; the floor's load as a mass before, while and after it is
/// lowered, and the tube's after; the column's height and bulk density.
struct Column {
    pellets: usize,
    mass: f64,
    poured_floor_mass: f64,
    floor_mass: f64,
    rest_floor_mass: f64,
    rest_tube_mass: f64,
    /// The friction the column mobilises on the tube while it slides: −F_y/ΣN of the tube.
    tube_friction: f64,
    height: f64,
    bulk_density: f64,
}

/// Mean of `column` over the rows with time in [from, to) (s).
fn window_mean(header: &[String], rows: &[Vec<f64>], name: &str, (from, to): (f64, f64)) -> Result<f64, String> {
    let (t, c) = (column(header, "time_s")?, column(header, name)?);
    let inside: Vec<f64> = rows.iter().filter(|r| r[t] >= from - 1e-9 && r[t] < to - 1e-9).map(|r| r[c]).collect();
    mean(&inside).ok_or_else(|| format!("no `{name}` rows in {from}–{to} s"))
}

fn run_column(ctx: &mut Ctx, tube: &Tube, pellets: usize, seed: u64) -> Result<(String, Column), String> {
    let name = format!("{}-{pellets}-seed-{seed}", tube.name);
    let ids: Vec<String> = (0..pellets).map(|i| i.to_string()).collect();
    let mut overrides = sets(&[
        &format!("seed={seed}"),
        &format!("particles.0.pour.count={pellets}"),
        "output.interval=0.01",
        &format!("output.trajectory={{ ids = [{}], interval = 0.35 }}", ids.join(", ")),
    ]);
    overrides.extend(sets(tube.geometry));
    ctx.case(&name, JANSSEN, &overrides)?;
    let dir = ctx.run_dir(&name);
    let (h, rows) = read_numbers(&dir.join("walls.csv"))?;
    let load = |wall: &str, window| window_mean(&h, &rows, &format!("{wall}_fy_n"), window).map(|f| -f / G);
    let at_rest = (tube.at_rest, f64::INFINITY);
    let (poured_floor_mass, floor_mass) = (load("floor", tube.poured)?, load("floor", tube.sliding)?);
    let (rest_floor_mass, rest_tube_mass) = (load("floor", at_rest)?, load("tube", at_rest)?);
    let tube_friction =
        -window_mean(&h, &rows, "tube_fy_n", tube.sliding)? / window_mean(&h, &rows, "tube_normal_n", tube.sliding)?;
    // The settled column at the last trajectory sample: height from the top 3 % of centres,
    // bulk density in the core one diameter clear of the tube, the floor and the surface.
    let (h, rows) = read_numbers(&dir.join("trajectory.csv"))?;
    let ct = column(&h, "t")?;
    let bed = SettledBed::at(&h, &rows, rows.iter().map(|r| r[ct]).fold(f64::NAN, f64::max))?;
    let d = 2.0 * PELLET_RADIUS;
    let floor_y = bed.lowest - PELLET_RADIUS;
    let (_, bulk_density) = bed.core_density(floor_y + d, tube.radius - d);
    let top = bed.top;
    let mass = pellets as f64 * pellet_mass();
    Ok((
        name,
        Column {
            pellets,
            mass,
            poured_floor_mass,
            floor_mass,
            rest_floor_mass,
            rest_tube_mass,
            tube_friction,
            height: top + PELLET_RADIUS - floor_y,
            bulk_density,
        },
    ))
}

impl Column {
    /// The seeds' mean of every figure (one fill).
    fn mean(runs: &[Column]) -> Column {
        let avg = |f: fn(&Column) -> f64| mean(&runs.iter().map(f).collect::<Vec<_>>()).unwrap_or(f64::NAN);
        Column {
            pellets: runs[0].pellets,
            mass: runs[0].mass,
            poured_floor_mass: avg(|c| c.poured_floor_mass),
            floor_mass: avg(|c| c.floor_mass),
            rest_floor_mass: avg(|c| c.rest_floor_mass),
            rest_tube_mass: avg(|c| c.rest_tube_mass),
            tube_friction: avg(|c| c.tube_friction),
            height: avg(|c| c.height),
            bulk_density: avg(|c| c.bulk_density),
        }
    }
}

/// What one tube gave: its diameter, the fitted saturation mass and Janssen's K.
struct TubeFit {
    diameter: f64,
    saturation: f64,
    k: f64,
}

pub(super) fn check_janssen(ctx: &mut Ctx) -> Result<Section, String> {
    let tubes: &[&Tube] = if ctx.quick { &[&NARROW] } else { &[&NARROW, &WIDE] };
    let describe = |t: &Tube| {
        format!(
            "D = {:.0} mm = {:.0} d: {} pellets, each poured with seed{} {}, the floor lowered from {} to {} s \
             and its load averaged over {}–{} s",
            2e3 * t.radius,
            t.radius / PELLET_RADIUS,
            t.fills.map(|n| n.to_string()).join(", "),
            if t.seeds.len() > 1 { "s" } else { "" },
            t.seeds.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(" and "),
            t.lowered.0,
            t.lowered.1,
            t.sliding.0,
            t.sliding.1
        )
    };
    let mut s = Section::new(
        "janssen",
        "Janssen's silo: the floor's load saturates with the fill",
        format!(
            "The paper's pellets (d = 3 mm, μ = {PELLET_FRICTION}, K1 = 375 N/m, e = 0.5) poured into a vertical steel \
             tube (μ_w = {WALL_FRICTION}) settle on a floor that is then lowered at 1 mm/s (a wall `translation`), \
             so that the column slides down the tube and the wall friction is mobilised upward, as Janssen \
             assumes (a poured column's need not be: pours from tens of diameters can leave the floor carrying \
             more than the weight, the reverse Janssen effect); how fully, the tube's friction over its \
             contacts' normal force (−F_y/ΣN, `walls.csv`) tells. The \
             floor's load while the column slides (`walls.csv`) is compared with Janssen (1895), M_app = M_sat·(1 − exp(−M/M_sat)), \
             M_sat = ρ_b·π·D³/(16·μ_w·K), fitted with its one parameter M_sat to the seeds' mean of each tube. {}.",
            tubes.iter().map(|t| describe(t)).collect::<Vec<_>>().join("; ")
        ),
    );
    let mut fits = Vec::new();
    for tube in tubes {
        fits.push(measure_tube(ctx, tube, &mut s)?);
    }
    if let [narrow, wide] = &fits[..] {
        s.rows.push(
            Row::new(
                "Janssen's K against the tube's width",
                format!(
                    "one K for both: M_sat ∝ D³, a ratio of {:.0} (a narrow tube's ordered wall layer could make K depend on D/d)",
                    (wide.diameter / narrow.diameter).powi(3)
                ),
                "Janssen 1895",
            )
            .ours(format!(
                "{:.0} d: K = {:.2}; {:.0} d: K = {:.2} (M_sat {:.0} and {:.0} pellets, a ratio of {:.2})",
                narrow.diameter / (2.0 * PELLET_RADIUS),
                narrow.k,
                wide.diameter / (2.0 * PELLET_RADIUS),
                wide.k,
                narrow.saturation / pellet_mass(),
                wide.saturation / pellet_mass(),
                wide.saturation / narrow.saturation
            ))
            .tol("— (one width step, one seed for the wide tube)")
            .verdict(Verdict::Info),
        );
    }
    Ok(s)
}

/// Runs one tube's fills, adds its rows and plot to `s`, and returns its fit.
fn measure_tube(ctx: &mut Ctx, tube: &Tube, s: &mut Section) -> Result<TubeFit, String> {
    let diameter = 2.0 * tube.radius;
    let label = format!("D = {:.0} mm", diameter * 1e3);
    let mut columns = Vec::new();
    let mut spread: f64 = 0.0;
    for pellets in tube.fills {
        let mut runs = Vec::new();
        for &seed in tube.seeds {
            let (name, c) = run_column(ctx, tube, pellets, seed)?;
            s.runs.push(name);
            runs.push(c);
        }
        let ratios: Vec<f64> = runs.iter().map(|c| c.floor_mass / c.mass).collect();
        let m = mean(&ratios).unwrap_or(f64::NAN);
        spread = ratios.iter().map(|r| (r / m - 1.0).abs()).fold(spread, f64::max);
        columns.push(Column::mean(&runs));
    }
    let source = "Janssen 1895 (Sperl, Granular Matter 8 (2006) 59); Bertho et al., PRL 90 (2003) 144301";
    let balance =
        columns.iter().map(|c| ((c.rest_floor_mass + c.rest_tube_mass) / c.mass - 1.0).abs()).fold(0.0, f64::max);
    s.rows.push(
        Row::new(
            format!("{label}: floor + tube loads against the weight at rest ({} s on), every fill", tube.at_rest),
            "1 (static equilibrium)",
            "Newton",
        )
        .ours(format!("worst {:.2} %", 100.0 * balance))
        .tol("±1 % (the latching contacts keep a settled bed ringing)")
        .verdict(Verdict::of(balance <= 0.01)),
    );
    let points: Vec<(f64, f64)> = columns.iter().map(|c| (c.mass, c.floor_mass)).collect();
    let saturation = fit_janssen(&points).ok_or("no Janssen fit: a floor carries nothing")?;
    let seeds = match tube.seeds.len() {
        1 => "one seed".to_string(),
        n => format!("mean of {n} seeds"),
    };
    for c in &columns {
        let fit = janssen_apparent_mass(c.mass, saturation);
        s.rows.push(
            Row::new(
                format!(
                    "{label}, {} pellets (H = {:.1} D): floor load M_app/M while sliding",
                    c.pellets,
                    c.height / diameter
                ),
                format!("{:.3} (Janssen fit)", fit / c.mass),
                source,
            )
            .ours(format!("{:.3} ({seeds})", c.floor_mass / c.mass))
            .diff(pct(c.floor_mass, fit))
            .tol("±10 %")
            .verdict(Verdict::of((c.floor_mass / fit - 1.0).abs() <= 0.1)),
        );
    }
    if tube.seeds.len() > 1 {
        s.rows.push(
            Row::new(format!("{label}: seed-to-seed scatter of M_app/M"), "—", "this check")
                .ours(format!("up to ±{:.1} % about the seeds' mean", 100.0 * spread))
                .tol("— (the sampling error of one fill)")
                .verdict(Verdict::Info),
        );
    }
    let falling = columns.windows(2).all(|w| w[1].floor_mass / w[1].mass < w[0].floor_mass / w[0].mass);
    s.rows.push(
        Row::new(format!("{label}: M_app/M as the fill grows"), "falls (the wall carries a growing share)", source)
            .ours(columns.iter().map(|c| format!("{:.3}", c.floor_mass / c.mass)).collect::<Vec<_>>().join(" → "))
            .tol("strictly falling")
            .verdict(Verdict::of(falling)),
    );
    s.rows.push(
        Row::new(
            format!(
                "{label}: floor load M_app/M poured ({}–{} s) and stopped again ({} s on)",
                tube.poured.0, tube.poured.1, tube.at_rest
            ),
            "poured: any (a pour's wall friction points every way); stopped: near the sliding value",
            "Janssen's assumption; the reverse Janssen effect of pours",
        )
        .ours(
            columns
                .iter()
                .map(|c| {
                    format!("{}: {:.3}, {:.3}", c.pellets, c.poured_floor_mass / c.mass, c.rest_floor_mass / c.mass)
                })
                .collect::<Vec<_>>()
                .join("; "),
        )
        .tol("— (the protocol's reason)")
        .verdict(Verdict::Info),
    );
    // Janssen's law holds the wall's friction fully mobilised: μ_w·σ_h on every bit of the wall.
    let mobilised: Vec<f64> = columns.iter().map(|c| c.tube_friction).collect();
    let least = mobilised.iter().copied().fold(f64::INFINITY, f64::min);
    s.rows.push(
        Row::new(
            format!("{label}: friction mobilised on the tube while sliding, −F_y/ΣN, every fill"),
            format!("μ_w = {WALL_FRICTION} (Janssen: the wall friction fully mobilised, upward)"),
            "Janssen's assumption",
        )
        .ours(mobilised.iter().map(|m| format!("{m:.3}")).collect::<Vec<_>>().join(", "))
        .diff(pct(least, WALL_FRICTION))
        .tol("≥ 0.9 μ_w at every fill")
        .verdict(Verdict::of(least >= 0.9 * WALL_FRICTION)),
    );
    let rho_b = mean(&columns.iter().map(|c| c.bulk_density).collect::<Vec<_>>()).unwrap_or(f64::NAN);
    let k = rho_b * std::f64::consts::PI * diameter.powi(3) / (16.0 * WALL_FRICTION * saturation);
    // The fit gives the product μ·K; at the friction actually mobilised, K is larger.
    let mobilised_mean = mean(&mobilised).unwrap_or(f64::NAN);
    let k_mobilised = k * WALL_FRICTION / mobilised_mean;
    let phi = PELLET_FRICTION.atan();
    let (rankine, jaky) = ((1.0 - phi.sin()) / (1.0 + phi.sin()), 1.0 - phi.sin());
    s.rows.push(
        Row::new(
            format!("{label}: Janssen's K from the fitted M_sat"),
            format!(
                "Rankine active {rankine:.2}, Jaky at rest {jaky:.2} (φ = atan μ = {:.1}°); lower where the wall \
                 friction is not fully mobilised",
                phi.to_degrees()
            ),
            "Rankine 1857; Jaky 1944",
        )
        .ours(format!(
            "K = {k:.2} at μ_w, {k_mobilised:.2} at the mobilised {mobilised_mean:.3} (M_sat = {:.1} g = {:.0} \
             pellets; ρ_b = {rho_b:.0} kg/m³ = {:.3} × 945)",
            saturation * 1e3,
            saturation / pellet_mass(),
            rho_b / PELLET_DENSITY
        ))
        .tol("— (K is the fit's parameter)")
        .verdict(Verdict::Info),
    );
    let mut plot =
        LinePlot::new(format!("Janssen's silo, {label}"), "pellets in the tube (g)", "load on the floor (g)");
    plot.legend = SeriesLabelPosition::UpperLeft;
    let largest = columns.iter().map(|c| c.mass).fold(0.0, f64::max) * 1.1;
    let curve = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
        (0..=50).map(|k| largest * k as f64 / 50.0).map(|m| (m * 1e3, f(m) * 1e3)).collect()
    };
    plot.curves.push(Curve::new("hydrostatic (no wall friction)", curve(&|m| m)).styled(Style::Dashed));
    plot.curves.push(
        Curve::new(format!("Janssen, K = {k:.2}"), curve(&|m| janssen_apparent_mass(m, saturation)))
            .styled(Style::Line),
    );
    plot.curves.push(Curve::new("screwdem", columns.iter().map(|c| (c.mass * 1e3, c.floor_mass * 1e3)).collect()));
    if let Some(f) = ctx.figure(tube.name, &plot) {
        s.figures.push((
            f,
            format!("{label}: floor load against the fill, with Janssen's law fitted and the hydrostatic line."),
        ));
    }
    Ok(TubeFit { diameter, saturation, k })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fit recovers the M_sat of exact Janssen data, and the law's limits hold: M_app → M
    /// for a shallow fill, → M_sat for a deep one.
    #[test]
    fn janssen_fit_recovers_the_saturation_mass() {
        let sat = 0.0153;
        let points: Vec<(f64, f64)> =
            [0.0067, 0.0134, 0.0267].iter().map(|&m| (m, janssen_apparent_mass(m, sat))).collect();
        let fitted = fit_janssen(&points).unwrap();
        assert!((fitted / sat - 1.0).abs() < 1e-9, "fitted {fitted}");
        assert!((janssen_apparent_mass(1e-9, sat) / 1e-9 - 1.0).abs() < 1e-6);
        assert!((janssen_apparent_mass(100.0 * sat, sat) / sat - 1.0).abs() < 1e-12);
        // Noisy data: the fit lies between the single-point inversions.
        let noisy = [(0.0134, 0.0134 * 0.767), (0.0267, 0.0267 * 0.475)];
        let fitted = fit_janssen(&noisy).unwrap();
        let single: Vec<f64> = noisy.iter().map(|&p| fit_janssen(&[p]).unwrap()).collect();
        assert!(fitted > single[1].min(single[0]) && fitted < single[1].max(single[0]), "{fitted} vs {single:?}");
        assert_eq!(fit_janssen(&[(0.01, 0.0)]), None, "a floor carrying nothing has no fit");
    }

    /// Each tube's windows follow its scenario's floor motion: the floor moves at 1 mm/s over
    /// `lowered`, after the poured window and around the sliding one, and stops before the
    /// at-rest window, which ends with the run. Its wall has the tube's `radius`, which sets
    /// D in M_sat: a pellet 0.5 mm from the wall (measured with the tube's radius) overlaps it
    /// by 1 mm − 0.5 mm, and one 0.5 mm farther in does not touch it.
    #[test]
    fn each_tube_has_its_radius_and_times_its_windows_by_its_floor_motion() {
        for tube in [&NARROW, &WIDE] {
            let text = apply_overrides(tube.name, JANSSEN, &sets(tube.geometry)).unwrap();
            let scenario = Scenario::parse(tube.name, &text).unwrap();
            let sim = scenario.build_empty().unwrap();
            let (wall, pose) = (&sim.walls[0], sim.walls[0].pose(0.0));
            let overlaps = |gap: f64| {
                let mut found = Vec::new();
                let centre = glam::DVec3::new(tube.radius - gap, 0.1, 0.0);
                wall.contacts_at(&pose, centre, 1e-3, 0.0, |c| found.push(c.overlap));
                found
            };
            let touching = overlaps(5e-4);
            assert!(touching.len() == 1 && (touching[0] - 5e-4).abs() < 1e-12, "{}: {touching:?}", tube.name);
            assert!(overlaps(1.5e-3).is_empty(), "{}", tube.name);
            let motion = sim.walls[1].translation.expect("the floor is lowered");
            assert_eq!((motion.from, motion.until), tube.lowered, "{}", tube.name);
            assert_eq!(motion.velocity, glam::DVec3::new(0.0, -1.0e-3, 0.0), "{}", tube.name);
            let (from, until) = tube.lowered;
            assert!(tube.poured.1 <= from && from < tube.sliding.0 && tube.sliding.1 <= until, "{}", tube.name);
            assert!(until < tube.at_rest && tube.at_rest + 0.2 <= scenario.duration, "{}", tube.name);
        }
    }

    /// The wide tube's overrides make a valid scenario whose largest fill pours inside the
    /// wider tube, some pellets beyond the narrow tube's radius and above its top.
    #[test]
    fn the_wide_tube_pours_its_largest_fill_inside_it() {
        let pellets = WIDE.fills[2];
        let mut overrides = sets(&[&format!("particles.0.pour.count={pellets}")]);
        overrides.extend(sets(WIDE.geometry));
        let text = apply_overrides("janssen-wide", JANSSEN, &overrides).unwrap();
        let sim = Scenario::parse("janssen-wide", &text).unwrap().build().unwrap();
        let p = &sim.particles;
        assert_eq!(p.len(), pellets);
        let radial = |s: usize| p.position[s].x.hypot(p.position[s].z);
        assert!((0..p.len()).all(|s| radial(s) + p.radius[s] <= WIDE.radius && p.position[s].y > 0.0));
        assert!((0..p.len()).any(|s| radial(s) > NARROW.radius), "the pour fills the wider section");
        assert!((0..p.len()).any(|s| p.position[s].y > 0.38), "the pour rises above the narrow tube's top");
    }
}
