//! The full-suite checks on the paper's whole machine (open and restricted, 50–1120 rpm).

use super::*;

/// Time step for a screw speed: the paper's below 200 rpm, scaled down with the flight speed above.
pub(super) fn dt_for(rpm: f64) -> f64 {
    if rpm <= 200.0 { PAPER_DT } else { PAPER_DT * 200.0 / rpm }
}

/// Duration of a whole-machine case: 20 s as in the paper, 30 s at 50 rpm (so that the tracers
/// tagged at 6 s reach 4 D), 10 s above 200 rpm (still over 60 revolutions; the time step is smaller).
pub(super) fn duration_for(rpm: f64) -> f64 {
    if rpm < 75.0 {
        30.0
    } else if rpm > 200.0 {
        10.0
    } else {
        20.0
    }
}

/// The name of [`paper_case`]'s case (its run folder): `open-100`, `restricted-100-gap-3.5mm`.
fn paper_case_name(exit: &str, rpm: f64, tag: &str) -> String {
    format!("{exit}-{rpm}{}{tag}", if tag.is_empty() { "" } else { "-" })
}

/// Runs (once) the paper's machine with `exit` ("open" or "restricted") at `rpm`; `tag` and
/// `extra` make variants. Returns (case name, summary).
pub(super) fn paper_case(
    ctx: &mut Ctx,
    exit: &str,
    rpm: f64,
    tag: &str,
    extra: &[String],
) -> Result<(String, Value), String> {
    let name = paper_case_name(exit, rpm, tag);
    let base = if exit == "open" { OPEN } else { RESTRICTED };
    let duration = duration_for(rpm);
    let from = (duration * 0.3).min(6.0);
    let mut sets = vec![
        format!("operation.screw_rpm={rpm}"),
        format!("time.dt={:e}", dt_for(rpm)),
        format!("time.duration={duration}"),
        format!("probes.average_from={from}"),
        format!("probes.rtd.inject_at={from}"),
    ];
    sets.extend(extra.iter().cloned());
    let v = ctx.case(&name, base, &sets)?;
    Ok((name, v))
}

/// [`paper_case`] for a check that reports what it can: the case's summary (its name added to the
/// section's runs), or, when it could not be had (not run under `--report-only`, or its run
/// failed), a note in the section and `None`, so the rows that need it read not measured
/// instead of the whole check failing.
pub(super) fn paper_case_or_note(ctx: &mut Ctx, s: &mut Section, exit: &str, rpm: f64) -> Option<(String, Value)> {
    match paper_case(ctx, exit, rpm, "", &[]) {
        Ok((name, v)) => {
            if !s.runs.contains(&name) {
                s.runs.push(name.clone());
            }
            Some((name, v))
        }
        Err(e) => {
            s.notes.push(format!("{exit} {rpm} rpm: {e}"));
            None
        }
    }
}

pub(super) const PAPER_SPEEDS: [f64; 4] = [50.0, 75.0, 100.0, 125.0];

pub(super) fn histogram_curve(v: &Value, name: &str) -> Curve {
    let pts = nums(v, "coordination.histogram_with_walls")
        .into_iter()
        .enumerate()
        .map(|(k, h)| (k as f64, h.unwrap_or(f64::NAN)))
        .collect();
    Curve::new(name, pts)
}

pub(super) fn check_coordination(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "coordination",
        "Coordination number, open and restricted, 100 rpm (paper Fig. 6)",
        "Simultaneous contacts per pellet (pellets and walls together, the paper's \"total number of simultaneous \
         contacts\") over s = 2–4 D of the whole machine, averaged over the steady window.",
    );
    let open = paper_case_or_note(ctx, &mut s, "open", 100.0).map_or(Value::Null, |c| c.1);
    let res = paper_case_or_note(ctx, &mut s, "restricted", 100.0).map_or(Value::Null, |c| c.1);
    let (fo, fr) = (figures(&open), figures(&res));
    let source = "Moysey & Thompson 2005, §3.2, Fig. 6";
    for (label, f, target) in [("open", &fo, 4.0), ("restricted", &fr, 5.0)] {
        let row = Row::new(format!("{label}: mean coordination"), format!("≈ {target}"), source).tol("±1");
        s.rows.push(match f.coordination {
            Some(c) => row
                .ours(format!("{c:.2} (pellet–pellet {})", opt(f.coordination_pp, 2)))
                .diff(format!("{:+.2}", c - target))
                .verdict(Verdict::of((c - target).abs() <= 1.0)),
            None => row,
        });
    }
    let row = Row::new("open: fraction with more than 8 contacts", "virtually none", source).tol("< 2 %");
    s.rows.push(match fo.above_8 {
        Some(a) => row.ours(format!("{:.2} %", 100.0 * a)).verdict(Verdict::of(a < 0.02)),
        None => row,
    });
    let hist = nums(&res, "coordination.histogram_with_walls");
    let largest = hist.iter().enumerate().filter(|(_, h)| h.unwrap_or(0.0) >= 0.01).map(|(k, _)| k).max();
    let row =
        Row::new("restricted: largest count held by ≥ 1 % of pellets", "\"a significant portion … up to ten\"", source)
            .tol("9–11");
    s.rows.push(match largest {
        Some(k) => {
            row.ours(format!("{k}")).diff(format!("{:+}", k as i64 - 10)).verdict(Verdict::of((9..=11).contains(&k)))
        }
        None => row,
    });
    let row = Row::new("restricted − open mean", "≈ +1 (compaction adds contacts)", source).tol("> 0");
    s.rows.push(match (fo.coordination, fr.coordination) {
        (Some(o), Some(r)) => row.ours(format!("{:+.2}", r - o)).verdict(Verdict::of(r > o)),
        _ => row,
    });
    let mut plot =
        LinePlot::new("Coordination number, 100 rpm", "contacts per pellet (pellets and walls)", "fraction of pellets");
    plot.curves = [(&open, "open"), (&res, "restricted")]
        .into_iter()
        .filter(|(v, _)| !v.is_null())
        .map(|(v, name)| histogram_curve(v, name))
        .collect();
    if let Some(f) = ctx.figure("coordination_100rpm", &plot) {
        s.figures
            .push((f, "Distribution of contacts per pellet at 100 rpm, open and restricted (paper Fig. 6).".into()));
    }
    Ok(s)
}

pub(super) fn check_coordination_speed(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "coordination-speed",
        "Coordination shift with screw speed, open discharge (paper Fig. 7)",
        "The open machine at 50, 100, 200, 400, 700 and 1120 rpm. Above 200 rpm the time step shrinks in proportion \
         to the speed (4.72e-5·200/N s: the flight moves the same distance per step as at 200 rpm) and the run lasts \
         10 s (over 60 revolutions).",
    );
    let mut means = Vec::new();
    let mut plot = LinePlot::new(
        "Coordination number against screw speed, open",
        "contacts per pellet (pellets and walls)",
        "fraction of pellets",
    );
    for rpm in [50.0, 100.0, 200.0, 400.0, 700.0, 1120.0] {
        match paper_case(ctx, "open", rpm, "", &[]) {
            Ok((name, v)) => {
                s.runs.push(name);
                let f = figures(&v);
                plot.curves.push(histogram_curve(&v, &format!("{rpm} rpm")));
                means.push((rpm, f.coordination, nums(&v, "coordination.histogram_with_walls")));
            }
            Err(e) => s.notes.push(format!("{rpm} rpm: {e}")),
        }
    }
    let source = "Moysey & Thompson 2005, §3.2, Fig. 7";
    let text: Vec<String> = means.iter().map(|(r, c, _)| format!("{r}: {}", opt(*c, 2))).collect();
    let series: Vec<f64> = means.iter().filter_map(|m| m.1).collect();
    let monotone = series.len() >= 3 && series.windows(2).all(|w| w[1] <= w[0] + 0.1);
    s.rows.push(
        Row::new("mean coordination against speed", "shifts to fewer contacts as speed rises", source)
            .ours(text.join(", "))
            .tol("each speed ≤ the slower one + 0.1")
            .verdict(if series.len() >= 3 { Verdict::of(monotone) } else { Verdict::NotMeasured }),
    );
    let row = Row::new("1120 rpm: most common contact count", "1 (\"binary collisions\")", source).tol("exactly 1");
    let touching_row = Row::new(
        "1120 rpm: most common count of the pellets touching something (count ≥ 1)",
        "1, if the paper's histogram left out the pellets in free flight (it does not say)",
        source,
    );
    match means.iter().find(|m| m.0 == 1120.0) {
        Some((_, _, h)) if h.len() >= 2 => {
            let [(mode, share), (next, next_share)] = two_most_common(h);
            s.rows.push(
                row.ours(format!("{mode} ({:.1} %), then {next} ({:.1} %)", 100.0 * share, 100.0 * next_share))
                    .verdict(Verdict::of(mode == 1)),
            );
            s.rows.push(match most_common_touching(h) {
                Some(([(mode, share), (next, next_share)], free)) => touching_row
                    .ours(format!(
                        "{mode} ({:.1} % of them), then {next} ({:.1} %); {:.1} % of all pellets touch nothing",
                        100.0 * share,
                        100.0 * next_share,
                        100.0 * free
                    ))
                    .verdict(Verdict::Info),
                None => touching_row,
            });
        }
        _ => s.rows.extend([row, touching_row]),
    }
    if let Some(f) = ctx.figure("coordination_speed", &plot) {
        s.figures.push((f, "Distribution of contacts per pellet at each speed (paper Fig. 7).".into()));
    }
    Ok(s)
}

/// The two most common counts of a histogram (at least two bins; a missing share counts as 0)
/// with their shares, the lower count first on a tie.
fn two_most_common(histogram: &[Option<f64>]) -> [(usize, f64); 2] {
    let mut by_share: Vec<(usize, f64)> = histogram.iter().map(|x| x.unwrap_or(0.0)).enumerate().collect();
    by_share.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    [by_share[0], by_share[1]]
}

/// The two most common counts among the pellets that touch something (count ≥ 1), with their
/// shares of those pellets, and the share of all pellets touching nothing; `None` when fewer
/// than two counts above 0 are in the histogram or no pellet touches anything.
fn most_common_touching(histogram: &[Option<f64>]) -> Option<([(usize, f64); 2], f64)> {
    let touching = histogram.get(1..).filter(|t| t.len() >= 2)?;
    let total: f64 = touching.iter().map(|x| x.unwrap_or(0.0)).sum();
    if total <= 0.0 {
        return None;
    }
    let [(mode, share), (next, next_share)] = two_most_common(touching);
    let free = histogram[0].unwrap_or(0.0);
    Some(([(mode + 1, share / total), (next + 1, next_share / total)], free))
}

pub(super) fn check_velocity(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "velocity",
        "Velocity profiles at 2.5 D, whole machine (paper Fig. 8)",
        "Mixing-cup cross- and down-channel velocity at s = 2.5 D over V_b, open and restricted at 100 rpm, and the \
         cross-channel ratio across 50–125 rpm (open). Frames as in the `screw-section` check (the paper's is the lab frame).",
    );
    for exit in ["open", "restricted"] {
        let v = paper_case_or_note(ctx, &mut s, exit, 100.0).map_or(Value::Null, |c| c.1);
        let f = figures(&v);
        profile_rows(&mut s, &f, &format!("{exit} 100 rpm"), exit == "restricted");
        s.rows.retain(|r| !r.quantity.contains("coordination") && !r.quantity.contains("contacts"));
        if !v.is_null() {
            profile_figures(ctx, &mut s, &v, &format!("velocity_{exit}"), &format!("{exit}, 100 rpm, 2.5 D"));
        }
    }
    let mut ratios = Vec::new();
    for rpm in PAPER_SPEEDS {
        if let Some((_, v)) = paper_case_or_note(ctx, &mut s, "open", rpm)
            && let Some(c) = figures(&v).cross_lab
        {
            ratios.push((rpm, c));
        }
    }
    let values: Vec<f64> = ratios.iter().map(|r| r.1).collect();
    let spread =
        values.iter().copied().fold(f64::NEG_INFINITY, f64::max) - values.iter().copied().fold(f64::INFINITY, f64::min);
    s.rows.push(
        Row::new(
            "open: cross-channel ratio against speed, 50–125 rpm",
            "0.28 at every speed",
            "Moysey & Thompson 2005, §3.3",
        )
        .ours(ratios.iter().map(|(r, c)| format!("{r}: {c:.3}")).collect::<Vec<_>>().join(", "))
        .diff(format!("spread {spread:.3}"))
        .tol("spread ≤ 0.05")
        .verdict(if values.len() >= 3 { Verdict::of(spread <= 0.05) } else { Verdict::NotMeasured }),
    );
    Ok(s)
}

pub(super) fn check_throughput(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "throughput",
        "Throughput against Darnell–Mol, 50–125 rpm",
        "Steady discharge rate of the whole machine (second part of the run) against the Darnell–Mol plug-flow \
         prediction for the same geometry and friction at ρ_b = 0.55 × 945 kg/m³ (REFERENCES.md §C). Plug flow \
         assumes a full, compacted channel and a rigid plug; a gravity-fed DEM channel is looser, so we expect to be \
         below it (Brüning & Schöppner, Polymers 14 (2022) 256). Plug theory and the paper (§3.3) predict a constant \
         specific throughput G/N. Plug flow also assumes that the plug slides on every surface with the full \
         friction coefficient, along the pellets' slip on the barrel and against their down-channel motion on the \
         screw; the runs measure the friction the pellets exert at the barrel and at the screw over 0–4 D (its \
         magnitude Σ|F_t|/ΣN, and its part in those directions), and the same prediction with those coefficients \
         tells whether the difference lies in the friction balance.",
    );
    let mut plot = LinePlot::new("Specific throughput", "screw speed (rpm)", "G/N (kg/h per rpm)");
    for exit in ["open", "restricted"] {
        let mut points = Vec::new();
        let mut errors = Vec::new();
        let mut dm = Vec::new();
        for rpm in PAPER_SPEEDS {
            let Some((_, v)) = paper_case_or_note(ctx, &mut s, exit, rpm) else { continue };
            let (g, sd, plug) = (
                num(&v, "throughput.kg_per_h.mean"),
                num(&v, "throughput.kg_per_h.std"),
                num(&v, "throughput.darnell_mol_kg_per_h"),
            );
            if let (Some(g), Some(p)) = (g, plug) {
                points.push((rpm, g / rpm));
                errors.push(sd.unwrap_or(0.0) / rpm);
                dm.push((rpm, p / rpm));
                s.rows.push(
                    Row::new(
                        format!("{exit} {rpm} rpm: G"),
                        format!("below Darnell–Mol {p:.1} kg/h"),
                        "Darnell & Mol 1956 (Tadmor–Klein form)",
                    )
                    .ours(format!("{g:.1} ± {} kg/h", opt(sd, 1)))
                    .diff(pct(g, p))
                    .tol("G < G_DM")
                    .verdict(Verdict::of(g < p)),
                );
                if let (Some(fb), Some(fs), Some(theta), Some(pm), Some(pe)) = (
                    num(&v, "wall_friction.barrel.effective"),
                    num(&v, "wall_friction.screw.effective"),
                    num(&v, "wall_friction.barrel.direction_deg"),
                    num(&v, "throughput.darnell_mol_mobilised_kg_per_h"),
                    num(&v, "throughput.darnell_mol_effective_kg_per_h"),
                ) {
                    s.rows.push(
                        Row::new(
                            format!("{exit} {rpm} rpm: G against Darnell–Mol at the measured friction"),
                            format!(
                                "{pe:.1} kg/h (effective f_b = {fb:.3}, f_s = {fs:.3} at 0–4 D; {pm:.1} kg/h at the \
                                 mobilised magnitudes); slip angle on the barrel {theta:.1}°"
                            ),
                            "Darnell & Mol 1956 with the friction the pellets exert",
                        )
                        .ours(format!("{g:.1} kg/h"))
                        .diff(pct(g, pe))
                        .tol("± 20 %")
                        .verdict(Verdict::of((g / pe - 1.0).abs() <= 0.2)),
                    );
                }
                if let (Some(ratio), Some(angles), Some(rates)) = (
                    num(&v, "depth_profile.barrel_to_root_angular_speed"),
                    first_last(&nums(&v, "depth_profile.angle_deg")),
                    first_last(&nums(&v, "depth_profile.angular_speed_rad_per_s.mean")),
                ) {
                    s.rows.push(
                        Row::new(
                            format!("{exit} {rpm} rpm: the bed's angular speed, barrel over root (0–4 D)"),
                            "1 (a rigid plug turns at one rate)",
                            "the plug-flow assumption of Darnell & Mol 1956",
                        )
                        .ours(format!(
                            "{ratio:.2} ({:.2} → {:.2} rad/s root → barrel; moving at {:.0}° → {:.0}° from the \
                             circumferential)",
                            rates.0, rates.1, angles.0, angles.1
                        ))
                        .diff(format!("{:+.0} %", 100.0 * (ratio - 1.0)))
                        .verdict(Verdict::Info),
                    );
                }
            } else {
                s.rows.push(
                    Row::new(format!("{exit} {rpm} rpm: G"), "below Darnell–Mol", "Darnell & Mol 1956")
                        .ours("not measured: no steady discharge (see the run's warnings)"),
                );
            }
        }
        let sp: Vec<f64> = points.iter().filter(|p| p.0 <= 100.0).map(|p| p.1).collect();
        if let Some(m) = mean(&sp).filter(|_| sp.len() >= 2) {
            let spread = (sp.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - sp.iter().copied().fold(f64::INFINITY, f64::min))
                / m;
            s.rows.push(
                Row::new(
                    format!("{exit}: specific throughput over 50–100 rpm"),
                    "constant",
                    "Darnell & Mol 1956; Moysey & Thompson 2005 §3.3",
                )
                .ours(points.iter().map(|(r, g)| format!("{r}: {g:.3}")).collect::<Vec<_>>().join(", "))
                .diff(format!("(max − min)/mean {:.1} %", 100.0 * spread))
                .tol("≤ 15 %")
                .verdict(Verdict::of(spread <= 0.15)),
            );
        }
        plot.curves.push(Curve::new(format!("screwdem, {exit}"), points).with_errors(errors));
        if exit == "open" {
            plot.curves.push(Curve::new("Darnell–Mol (ρ_b = 520)", dm).styled(Style::Dashed));
        }
    }
    if let Some(f) = ctx.figure("specific_throughput", &plot) {
        s.figures.push((
            f,
            "Specific throughput G/N against speed; error bars: the standard deviation of the discharge rate.".into(),
        ));
    }
    Ok(s)
}

/// (plane s/D, bins x*, mean kPa) of each pressure profile.
pub(super) fn pressure_profiles(v: &Value) -> Vec<(f64, Vec<(f64, f64)>)> {
    profiles_at(v, "pressure_kpa")
}

/// The same for one entry of `pressure_faces_kpa`.
fn face_profiles(face: &Value) -> Vec<(f64, Vec<(f64, f64)>)> {
    profiles_at(face, "planes")
}

fn profiles_at(v: &Value, path: &str) -> Vec<(f64, Vec<(f64, f64)>)> {
    at(v, path)
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .map(|p| {
                    let x = nums(p, "x_bins");
                    let m = nums(p, "mean");
                    let pts = x.iter().zip(m).filter_map(|(x, m)| Some(((*x)?, m?))).collect();
                    (num(p, "plane_s_d").unwrap_or(f64::NAN), pts)
                })
                .collect()
        })
        .unwrap_or_default()
}

pub(super) fn check_pressure(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "pressure",
        "Pressure along the barrel (paper Fig. 5)",
        "Barrel-top transducer (6 mm face, our choice) at s = 3, 4, 5 D, sampled 10 times per revolution and binned \
         by the cross-channel position of the channel under it, 100 rpm. The torpedo gap (4.5 mm) is our choice: the \
         paper sized it for about 15 kPa without giving it (see the `sensitivity` check).",
    );
    let res = paper_case_or_note(ctx, &mut s, "restricted", 100.0).map_or(Value::Null, |c| c.1);
    let open = paper_case_or_note(ctx, &mut s, "open", 100.0).map_or(Value::Null, |c| c.1);
    let source = "Moysey & Thompson 2005, §3.1, Fig. 5";
    let peak = |pts: &[(f64, f64)]| pts.iter().map(|p| p.1).fold(f64::NAN, f64::max);
    let rp = pressure_profiles(&res);
    // Planes without samples (no pellets under the transducer yet) are left out.
    let peaks: Vec<(f64, f64)> = rp.iter().map(|(z, p)| (*z, peak(p))).filter(|p| p.1.is_finite()).collect();
    let text = peaks.iter().map(|(z, p)| format!("{z} D: {p:.1} kPa")).collect::<Vec<_>>().join(", ");
    let last = peaks.last().filter(|p| rp.last().is_some_and(|q| q.0 == p.0)).map(|p| p.1);
    s.rows.push(
        Row::new("restricted: mid-channel pressure at 5 D", "order 15 kPa", source)
            .ours(text.clone())
            .diff(last.map_or("—".into(), |p| pct(p, 15.0)))
            .tol("5–50 kPa (order of magnitude)")
            .verdict(last.map_or(Verdict::NotMeasured, |p| Verdict::of((5.0..=50.0).contains(&p)))),
    );
    let rising = peaks.len() >= 3 && peaks.windows(2).all(|w| w[1].1 > w[0].1);
    s.rows.push(
        Row::new("restricted: rising along z", "rises exponentially toward the exit", source)
            .ours(text)
            .tol("p(3 D) < p(4 D) < p(5 D)")
            .verdict(if peaks.len() >= 3 { Verdict::of(rising) } else { Verdict::NotMeasured }),
    );
    if peaks.len() >= 3 && rising {
        let (r1, r2) = (peaks[1].1 / peaks[0].1, peaks[2].1 / peaks[1].1);
        s.rows.push(
            Row::new("restricted: exponential (equal ratios per D)", "p(4)/p(3) ≈ p(5)/p(4) > 1", source)
                .ours(format!("{r1:.2}, {r2:.2}"))
                .diff(format!("ratio of ratios {:.2}", r2 / r1))
                .tol("both > 1, within a factor 2 of each other")
                .verdict(Verdict::of(r1 > 1.0 && r2 > 1.0 && (r2 / r1) < 2.0 && (r1 / r2) < 2.0)),
        );
    }
    for (z, pts) in &rp {
        if pts.len() < 4 {
            continue;
        }
        let edge = 0.5 * (pts[0].1 + pts[pts.len() - 1].1);
        let max = peak(pts);
        s.rows.push(
            Row::new(
                format!("restricted {z} D: pressure near the flights"),
                "close to zero, maximal mid-channel",
                source,
            )
            .ours(format!("edges {edge:.2} kPa, peak {max:.2} kPa"))
            .diff(format!("edge/peak {:.2}", edge / max))
            .tol("edge/peak ≤ 0.3")
            .verdict(Verdict::of(edge <= 0.3 * max)),
        );
    }
    let op = pressure_profiles(&open);
    let open_peak = op.iter().map(|(_, p)| peak(p)).fold(f64::NAN, f64::max);
    s.rows.push(
        Row::new("open: pressure", "very close to zero", source)
            .ours(format!("largest bin {open_peak:.2} kPa"))
            .tol("< 25 % of the restricted peak")
            .verdict(match last {
                Some(r) if open_peak.is_finite() => Verdict::of(open_peak < 0.25 * r),
                _ => Verdict::NotMeasured,
            }),
    );
    let mut plot =
        LinePlot::new("Barrel-top pressure, 100 rpm", "x* of the channel under the transducer", "pressure (kPa)");
    for (label, profiles) in [("restricted", &rp), ("open", &op)] {
        for (z, pts) in profiles.iter() {
            let mut c = Curve::new(format!("{label} {z} D"), pts.clone());
            if label == "open" {
                c = c.styled(Style::Dashed);
            }
            plot.curves.push(c);
        }
    }
    if let Some(f) = ctx.figure("pressure", &plot) {
        s.figures.push((f, "Cross-channel pressure profiles at 3, 4 and 5 D (paper Fig. 5).".into()));
    }
    Ok(s)
}

/// The RTD of one injection at one plane, rebuilt from the summary.
pub(super) fn rtd_of(v: &Value, injection: &str, plane: f64) -> Option<Rtd> {
    let list = at(v, "rtd")?.as_array()?;
    let e = list.iter().find(|e| {
        e.get("injection").and_then(Value::as_str) == Some(injection)
            && num(e, "plane_s_d").is_some_and(|p| (p - plane).abs() < 1e-6)
    })?;
    let mean = num(e, "mean_residence_time_s")?;
    let lambda: Vec<f64> = nums(e, "lambda").into_iter().flatten().collect();
    let cumulative: Vec<f64> = nums(e, "F").into_iter().flatten().collect();
    (!lambda.is_empty() && lambda.len() == cumulative.len()).then(|| Rtd {
        mean,
        times: lambda.iter().map(|l| l * mean).collect(),
        lambda,
        cumulative,
    })
}

pub(super) fn check_rtd(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "rtd",
        "Residence time distributions (paper Figs. 9–10)",
        "Cumulative RTD F(λ) of tracers tagged at 6 s (a layer in the feed throat, and the pellets in the channel just \
         beyond the opening), at the planes s = 0–4 D. Mixedness is measured by the Kolmogorov–Smirnov distance to the \
         perfectly mixed F = 1 − e^{−λ} (`screwdem::measure::rtd::distance_to`): smaller is more mixed.",
    );
    let source9 = "Moysey & Thompson 2005, §3.4, Fig. 9";
    let source10 = "Moysey & Thompson 2005, §3.4, Fig. 10";
    let res = paper_case_or_note(ctx, &mut s, "restricted", 100.0).map_or(Value::Null, |c| c.1);
    let ks: Vec<(f64, f64)> = (0..=4)
        .filter_map(|p| rtd_of(&res, "feed_throat", p as f64).map(|r| (p as f64, distance_to(&r, perfect_mixing))))
        .collect();
    let row = Row::new(
        "restricted 100 rpm, feed-throat tracer: KS distance to perfect mixing at 0 → 4 D",
        "falls downstream (more mixed)",
        source9,
    )
    .tol("KS(4 D) < KS(0 D)");
    s.rows.push(match (ks.first(), ks.last()) {
        (Some(a), Some(b)) if ks.len() >= 2 => row
            .ours(ks.iter().map(|(p, k)| format!("{p} D: {k:.3}")).collect::<Vec<_>>().join(", "))
            .diff(format!("{:+.3}", b.1 - a.1))
            .verdict(Verdict::of(b.1 < a.1)),
        _ => row,
    });
    let mut plot = LinePlot::new("Cumulative RTD, restricted, 100 rpm, feed-throat tracer", "λ = t/t̄", "F(λ)");
    plot.legend = SeriesLabelPosition::LowerRight;
    plot.x_range = Some(0.0..2.5);
    for p in 0..=4 {
        if let Some(r) = rtd_of(&res, "feed_throat", p as f64) {
            plot.curves.push(
                Curve::new(format!("{p} D"), r.lambda.iter().copied().zip(r.cumulative.iter().copied()).collect())
                    .styled(Style::Line),
            );
        }
    }
    plot.curves.push(
        Curve::new("perfect mixing", (0..=50).map(|k| k as f64 * 0.05).map(|l| (l, perfect_mixing(l))).collect())
            .styled(Style::Dashed),
    );
    plot.curves
        .push(Curve::new("plug flow", vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (2.5, 1.0)]).styled(Style::Dashed));
    if let Some(f) = ctx.figure("rtd_restricted_100", &plot) {
        s.figures.push((f, "F(λ) at 0–4 D for the feed-throat tracer, restricted, 100 rpm (paper Fig. 9).".into()));
    }
    for exit in ["open", "restricted"] {
        for rpm in [50.0, 100.0] {
            let Some((_, v)) = paper_case_or_note(ctx, &mut s, exit, rpm) else { continue };
            let ft = rtd_of(&v, "feed_throat", 4.0).map(|r| distance_to(&r, perfect_mixing));
            let sc = rtd_of(&v, "screw_channel", 4.0).map(|r| distance_to(&r, perfect_mixing));
            let row = Row::new(
                format!("{exit} {rpm} rpm at 4 D: feed-throat vs screw-channel tracer"),
                "feed-throat tracer more mixed",
                source10,
            )
            .tol("KS(feed throat) < KS(channel)");
            s.rows.push(match (ft, sc) {
                (Some(a), Some(b)) => {
                    row.ours(format!("KS {a:.3} vs {b:.3}")).diff(format!("{:+.3}", a - b)).verdict(Verdict::of(a < b))
                }
                _ => row,
            });
        }
    }
    Ok(s)
}

pub(super) fn check_temperature(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "temperature",
        "Cross-channel temperature at 4 D (paper Figs. 11–12)",
        "Mean pellet temperature in the channel core (x*, y* in 0.25–0.75) against the rest of the cross-section \
         (near the barrel, root and flights); walls at 80 °C, pellets fed at 25 °C; k = 0.44 W/(m·K), c_p = 1900 J/(kg·K) \
         (not in the paper).",
    );
    let source = "Moysey & Thompson 2005, §3.5, Figs. 11–12";
    let mut cores = Vec::new();
    for (exit, rpm) in [("open", 100.0), ("restricted", 100.0), ("open", 50.0), ("open", 125.0)] {
        let Some((_, v)) = paper_case_or_note(ctx, &mut s, exit, rpm) else { continue };
        let (core, wall) = (num(&v, "temperature_c.core_mean"), num(&v, "temperature_c.wall_mean"));
        cores.push((exit, rpm, core));
        if rpm == 100.0 {
            let row =
                Row::new(format!("{exit} {rpm} rpm: wall − core temperature"), "several degrees (core colder)", source)
                    .tol("≥ 2 °C");
            s.rows.push(match (core, wall) {
                (Some(c), Some(w)) => row
                    .ours(format!("core {c:.2} °C, near walls {w:.2} °C"))
                    .diff(format!("{:+.2} °C", w - c))
                    .verdict(Verdict::of(w - c >= 2.0)),
                _ => row,
            });
        }
    }
    let at_speed = |rpm: f64| cores.iter().find(|c| c.0 == "open" && c.1 == rpm).and_then(|c| c.2);
    let row = Row::new("open: core temperature at 125 vs 50 rpm", "colder at higher speed (shorter residence)", source)
        .tol("T(125) < T(50)");
    s.rows.push(match (at_speed(50.0), at_speed(125.0)) {
        (Some(a), Some(b)) => row
            .ours(format!("{a:.2} °C at 50, {b:.2} °C at 125"))
            .diff(format!("{:+.2} °C", b - a))
            .verdict(Verdict::of(b < a)),
        _ => row,
    });
    Ok(s)
}

pub(super) fn check_pulsing(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "pulsing",
        "Solids pulsing: discharge spectrum peak at the screw frequency",
        "Dominant frequency of the discharge rate (stats rows over the steady window) against the screw frequency N/60, \
         and of the flow through the plane s = 2 D inside the conveying zone: the paper's \"periodic filling of the \
         screw channel\" makes the bulk flow pulsate, which a restriction at the exit may smooth. Beside each peak: \
         the amplitude of the rate's spectrum at N/60 over the mean rate, and the median amplitude of the spectrum \
         (its noise floor: single pellets crossing), from throughput.csv over the second half of the run.",
    );
    for exit in ["open", "restricted"] {
        for rpm in PAPER_SPEEDS {
            let Some((name, v)) = paper_case_or_note(ctx, &mut s, exit, rpm) else { continue };
            let f = rpm / 60.0;
            let pulse = PulseSpectra::of(&ctx.run_dir(&name).join("throughput.csv"), f);
            let amplitude = |column: &str| match pulse.as_ref().ok().and_then(|p| p.get(column)) {
                Some(a) => format!(
                    "; at N/60 {:.1} % of the mean {:.1} kg/h (noise floor {:.1} %)",
                    100.0 * a.at_screw_frequency / a.mean,
                    a.mean,
                    100.0 * a.median / a.mean
                ),
                None => String::new(),
            };
            let row = Row::new(
                format!("{exit} {rpm} rpm: spectrum peak"),
                format!("{f:.3} Hz"),
                "Moysey & Thompson 2005, §3.1",
            )
            .tol("±10 %");
            // A measured peak within 10 % of N/60 passes; an unmeasured one stays not measured.
            let judged = |row: Row, peak: Option<f64>, column: &str| match peak {
                Some(p) => row
                    .ours(format!("{p:.3} Hz{}", amplitude(column)))
                    .diff(pct(p, f))
                    .verdict(Verdict::of((p / f - 1.0).abs() <= 0.1)),
                None => row,
            };
            s.rows.push(judged(row, num(&v, "throughput.spectrum_peak_hz"), "exit_kg"));
            let row = Row::new(
                format!("{exit} {rpm} rpm: spectrum peak of the flow through s = 2 D"),
                format!("{f:.3} Hz"),
                "Moysey & Thompson 2005, §3.1",
            )
            .tol("±10 %");
            s.rows.push(judged(row, plane_spectrum_peak(&v, 2.0), &screwdem_io::probes::plane_column(2.0)));
        }
    }
    Ok(s)
}

/// Amplitudes of the spectrum of one rate series (kg/h).
struct PulseAmplitude {
    mean: f64,
    /// At the frequency bin nearest the screw frequency.
    at_screw_frequency: f64,
    /// Median over all frequencies: the noise floor.
    median: f64,
}

/// The rate spectra of each cumulative-mass column of a run's `throughput.csv`.
struct PulseSpectra(BTreeMap<String, PulseAmplitude>);

impl PulseSpectra {
    /// Rates between consecutive rows from half the run on (as `summary.json` uses), their
    /// spectra, and the amplitudes at `frequency` (Hz).
    fn of(path: &Path, frequency: f64) -> Result<Self, String> {
        let (header, rows) = read_numbers(path)?;
        let end = rows.last().map_or(0.0, |r| r[0]);
        let rows: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] >= 0.5 * end).collect();
        let interval = rows.windows(2).next().map_or(0.0, |w| w[1][0] - w[0][0]);
        let mut out = BTreeMap::new();
        for (c, name) in header.iter().enumerate().skip(1) {
            let rates: Vec<f64> = rows.windows(2).map(|w| (w[1][c] - w[0][c]) / (w[1][0] - w[0][0]) * 3600.0).collect();
            let spectrum = screwdem::measure::signal::spectrum(&rates, interval);
            let (Some(mean), Some(nearest)) = (
                mean(&rates),
                spectrum.iter().min_by(|a, b| (a.0 - frequency).abs().total_cmp(&(b.0 - frequency).abs())),
            ) else {
                continue;
            };
            let mut amplitudes: Vec<f64> = spectrum.iter().map(|p| p.1).collect();
            amplitudes.sort_by(f64::total_cmp);
            let median = amplitudes[amplitudes.len() / 2];
            out.insert(name.clone(), PulseAmplitude { mean, at_screw_frequency: nearest.1, median });
        }
        Ok(Self(out))
    }

    fn get(&self, column: &str) -> Option<&PulseAmplitude> {
        self.0.get(column).filter(|a| a.mean > 0.0)
    }
}

/// Dominant frequency (Hz) of the flow through the throughput plane at `s_d` diameters
/// (`summary.json` `throughput.planes`), when that plane was measured.
pub(super) fn plane_spectrum_peak(v: &Value, s_d: f64) -> Option<f64> {
    at(v, "throughput.planes")?
        .as_array()?
        .iter()
        .find(|plane| num(plane, "plane_s_d").is_some_and(|s| (s - s_d).abs() < 1e-9))
        .and_then(|plane| num(plane, "spectrum_peak_hz"))
}

/// Barrel radius of the paper's machine (m).
pub(super) const BARREL_RADIUS: f64 = 0.0254;

/// Mean vertical velocity (m/s) of the throat mid-plane bins above the barrel top (y > R_b)
/// behind (z < 0) and ahead of (z > 0) the opening's centre, with the fraction of upward bins
/// in each half, from `profiles/throat_velocity.csv`.
pub(super) fn throat_halves(dir: &Path) -> Result<[(f64, f64); 2], String> {
    let (header, rows) = read_numbers(&dir.join("profiles/throat_velocity.csv"))?;
    let (z, y, vy) = (column(&header, "z_m")?, column(&header, "y_m")?, column(&header, "vy_m_s")?);
    let half = |front: bool| -> Result<(f64, f64), String> {
        let v: Vec<f64> =
            rows.iter().filter(|r| r[y] > BARREL_RADIUS && (r[z] > 0.0) == front).map(|r| r[vy]).collect();
        let m = mean(&v).ok_or("no throat bin above the barrel in this half")?;
        Ok((m, v.iter().filter(|&&x| x > 0.0).count() as f64 / v.len() as f64))
    };
    Ok([half(false)?, half(true)?])
}

pub(super) fn check_feed(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "feed",
        "Solids inflow: the screw fills from the hopper; recirculation in the feed opening",
        "Fill degree of the channel beyond the opening (s = 0–4 D) over the averaging window, and the mean vertical velocity of the feed throat's mid-plane bins (profiles/throat_velocity.csv) behind and ahead of the opening's centre.",
    );
    for rpm in [75.0, 100.0] {
        let Some((name, v)) = paper_case_or_note(ctx, &mut s, "open", rpm) else { continue };
        let (s_d, fraction) = (nums(&v, "fill_degree.s_d"), nums(&v, "fill_degree.fraction"));
        let conveying: Vec<f64> = s_d
            .iter()
            .zip(&fraction)
            .filter_map(|(a, f)| Some((a.as_ref()?, f.as_ref()?)))
            .filter(|(a, _)| (0.0..=4.0).contains(*a))
            .map(|(_, f)| *f)
            .collect();
        let row = Row::new(
            format!("open {rpm} rpm: fill degree over s = 0–4 D"),
            "filled from the hopper (flood feeding) within 2–5 s",
            "Moysey & Thompson 2005, Fig. 3 and §3.1",
        )
        .tol("≥ 0.3 (a loose packing fills 0.55–0.6)");
        s.rows.push(match mean(&conveying) {
            Some(f) => row.ours(format!("{f:.3}")).verdict(Verdict::of(f >= 0.3)),
            None => row,
        });
        let row = Row::new(
            format!("open {rpm} rpm: recirculation in the feed opening"),
            "pellets at the back drawn down into the screw, pushed up at the front",
            "Moysey & Thompson 2005, Fig. 3 and §3.1",
        )
        .tol(
            "back half moving down (mean v_y < 0) and a larger share of upward bins ahead of the centre than behind it",
        );
        s.rows.push(match throat_halves(&ctx.run_dir(&name)) {
            Ok([(back, up_back), (front, up_front)]) => row
                .ours(format!(
                    "mean v_y back {back:.4} m/s ({:.0} % bins up), front {front:.4} m/s ({:.0} % up)",
                    100.0 * up_back,
                    100.0 * up_front
                ))
                .verdict(Verdict::of(back < 0.0 && up_front > up_back)),
            Err(e) => {
                s.notes.push(format!("{name}: {e}"));
                row
            }
        });
    }
    Ok(s)
}

pub(super) fn check_seeds(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "seeds",
        "Error bars from three seeds, open 100 rpm",
        "The open machine at 100 rpm with three seeds (the preset's and two others): mean ± standard deviation over \
         the seeds of the key figures.",
    );
    let mut all = Vec::new();
    for (tag, extra) in
        [("", vec![]), ("seed-101", vec!["seed=101".to_string()]), ("seed-102", vec!["seed=102".to_string()])]
    {
        if let Ok((name, v)) = paper_case(ctx, "open", 100.0, tag, &extra) {
            s.runs.push(name);
            all.push(figures(&v));
        }
    }
    let items: [(&str, Getter); 5] = [
        ("throughput (kg/h)", |f| f.throughput),
        ("mean coordination", |f| f.coordination),
        ("cross-channel V_x/V_b (lab)", |f| f.cross_lab),
        ("down-channel V_z/V_b mid-channel (screw)", |f| f.down_mid_screw),
        ("drive torque (N·m)", |f| f.torque),
    ];
    for (label, get) in items {
        let v: Vec<f64> = all.iter().filter_map(get).collect();
        let row = Row::new(format!("{label}: seed-to-seed"), "—", "this suite")
            .tol(if label.starts_with("throughput") { "CV ≤ 10 %" } else { "—" });
        s.rows.push(match (mean(&v), std_dev(&v)) {
            (Some(m), Some(sd)) => {
                let r = row
                    .ours(format!("{m:.4} ± {sd:.4} ({} seeds)", v.len()))
                    .diff(format!("CV {:.1} %", 100.0 * sd / m.abs()));
                if label.starts_with("throughput") {
                    r.verdict(Verdict::of(sd / m.abs() <= 0.1))
                } else {
                    r.verdict(Verdict::Info)
                }
            }
            _ => row,
        });
    }
    Ok(s)
}

pub(super) fn check_sensitivity(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "sensitivity",
        "Parameters the paper leaves out",
        "Restricted 100 rpm with the torpedo gap at 3.5, 4.5 (default) and 5.5 mm and with the torpedo's cylinder \
         1 D long instead of 0.5 D (the gap's length, at the default gap; 2 D jammed in an 11 s run, \
         docs/validation.md), and in the default run the transducer face at 4 and 10 mm beside the default 6 mm \
         (every run measures the compared faces at the same samples, \
         `probes.pressure.compare_diameters`); open 100 rpm with the hopper 0.25 D, 0.5 D (default) and 1 D tall; \
         the periodic section with the tangential stiffness kt0 at 2/7 of K1 and at K1 instead of Mindlin's \
         2(1 − ν)/(2 − ν) = 0.70, beside the section's other seed. Reported, not judged.",
    );
    let peak = |profiles: Vec<(f64, Vec<(f64, f64)>)>| {
        profiles.last().map(|(_, p)| p.iter().map(|q| q.1).fold(f64::NAN, f64::max)).flatten_nan()
    };
    let variants: Vec<(&str, &str, Vec<String>)> = vec![
        ("restricted", "", vec![]),
        ("restricted", "gap-3.5mm", vec!["operation.torpedo.gap=0.0035".into()]),
        ("restricted", "gap-5.5mm", vec!["operation.torpedo.gap=0.0055".into()]),
        ("restricted", "torpedo-1D", vec!["operation.torpedo.length=0.0508".into()]),
        ("open", "", vec![]),
        ("open", "hopper-0.25D", vec!["extruder.hopper_height=0.0127".into()]),
        ("open", "hopper-1D", vec!["extruder.hopper_height=0.0508".into()]),
    ];
    for (exit, tag, extra) in variants {
        let role = if tag.is_empty() { "default" } else { "variant" };
        let (name, v) = match paper_case(ctx, exit, 100.0, tag, &extra) {
            Ok(case) => case,
            Err(e) => {
                // Not run (yet): a not-measured row saying why, so a report of the suite run in
                // pieces shows which variants are missing.
                s.rows.push(Row::new(paper_case_name(exit, 100.0, tag), role, "this suite").ours(e));
                continue;
            }
        };
        s.runs.push(name.clone());
        let f = figures(&v);
        s.rows.push(
            Row::new(name.clone(), role, "this suite")
                .ours(format!(
                    "G {} kg/h, peak p(5 D) {} kPa, coordination {}",
                    opt(f.throughput, 1),
                    opt(peak(pressure_profiles(&v)), 2),
                    opt(f.coordination, 2)
                ))
                .tol("— (sensitivity)")
                .verdict(Verdict::Info),
        );
        if exit == "restricted" && tag.is_empty() {
            let faces = at(&v, "pressure_faces_kpa").and_then(Value::as_array).cloned().unwrap_or_default();
            if faces.is_empty() {
                s.rows.push(
                    Row::new(format!("{name}: other transducer faces"), "4 and 10 mm", "this suite")
                        .ours("not measured: the run predates the compared faces"),
                );
            }
            for face in faces {
                let diameter = num(&face, "diameter_m").unwrap_or(f64::NAN);
                let planes = face_profiles(&face);
                s.rows.push(
                    Row::new(format!("{name}: transducer face {:.0} mm", diameter * 1e3), "variant", "this suite")
                        .ours(format!(
                            "peak p(5 D) {} kPa (the 6 mm face: {} kPa)",
                            opt(peak(planes), 2),
                            opt(peak(pressure_profiles(&v)), 2)
                        ))
                        .tol("— (sensitivity)")
                        .verdict(Verdict::Info),
                );
            }
        }
    }
    tangential_stiffness_rows(ctx, &mut s);
    Ok(s)
}

/// K1 of every contact law in `scenarios/screw-section.toml` (N/m).
const SECTION_K1: f64 = 375.0;

/// The tangential stiffness, which the paper does not give: the periodic section with kt0 at
/// 2/7 of K1 (the ratio LAMMPS and LIGGGHTS users often take) and at K1, against the default
/// Mindlin ratio 2(1 − ν)/(2 − ν) = 0.70 (ν = 0.46, kt0 = 263 N/m between pellets), each
/// difference set beside what the seed alone moves (the `numerics` check's seed 4).
fn tangential_stiffness_rows(ctx: &mut Ctx, s: &mut Section) {
    // Every case is asked for before any is required, so that `--case` can run any one of them.
    let base = section_base(ctx);
    let seed = section_other_seed(ctx);
    let contacts = SCREW_SECTION.matches("[[contact]]").count();
    let variants: Vec<(String, &str, Result<Value, String>)> = [(2.0 / 7.0, "2/7 K1"), (1.0, "K1")]
        .iter()
        .map(|(ratio, label)| {
            let kt0 = (ratio * SECTION_K1).round();
            let sets: Vec<String> = (0..contacts).map(|i| format!("contact.{i}.tangential.kt0={kt0}")).collect();
            let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
            let name = format!("screw-section-kt0-{kt0}");
            let v = ctx.case(&name, SCREW_SECTION, &section_sets(ctx, &sets));
            (name, *label, v)
        })
        .collect();
    let row = |name: &str, label: &str| {
        Row::new(format!("{name}: tangential stiffness kt0 = {label}"), "variant of `screw-section`", "this suite")
    };
    // A case not run (yet) gives a not-measured row saying why.
    let (base, seed) = match (base, seed) {
        (Ok(base), Ok(seed)) => (base, seed),
        (base, seed) => {
            let why = base.err().or(seed.err()).unwrap_or_default();
            s.rows.extend(variants.iter().map(|(name, label, _)| row(name, label).ours(why.clone())));
            return;
        }
    };
    let (fb, fs) = (figures(&base), figures(&seed));
    let items: [(&str, Getter, usize); 4] = [
        ("cross-channel V_x/V_b (lab)", |f| f.cross_lab, 3),
        ("V_z/V_b at the advancing face (lab)", |f| f.down_adv_lab, 3),
        ("coordination with walls", |f| f.coordination, 2),
        ("torque (N·m)", |f| f.torque, 4),
    ];
    for (name, label, v) in variants {
        let v = match v {
            Ok(v) => v,
            Err(e) => {
                s.rows.push(row(&name, label).ours(e));
                continue;
            }
        };
        s.runs.push(name.clone());
        let fv = figures(&v);
        let text = |f: &dyn Fn(Getter, usize) -> String| {
            items
                .iter()
                .map(|(what, get, digits)| format!("{what} {}", f(*get, *digits)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let delta = |a: &Figures, get: Getter, digits: usize| {
            get(a).zip(get(&fb)).map_or_else(|| "—".to_string(), |(a, b)| format!("{:+.*}", digits, a - b))
        };
        s.rows.push(
            row(&name, label)
                .ours(text(&|get, digits| opt(get(&fv), digits)))
                .diff(format!(
                    "against kt0 = 0.70 K1: {}; seed 4 against seed 3: {}",
                    text(&|get, digits| delta(&fv, get, digits)),
                    text(&|get, digits| delta(&fs, get, digits))
                ))
                .tol("— (sensitivity)")
                .verdict(Verdict::Info),
        );
    }
}

pub(super) trait FlattenNan {
    fn flatten_nan(self) -> Option<f64>;
}

impl FlattenNan for Option<f64> {
    fn flatten_nan(self) -> Option<f64> {
        self.filter(|x| x.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::{most_common_touching, two_most_common};

    /// The 1120 rpm histogram of the 3.5 s run (docs/validation.md): 0 contacts most common,
    /// then 1; a tie goes to the lower count, and a missing share counts as none.
    #[test]
    fn two_most_common_ranks_the_counts_by_share() {
        let h = [Some(0.261), Some(0.168), Some(0.149), Some(0.152), Some(0.138), None];
        assert_eq!(two_most_common(&h), [(0, 0.261), (1, 0.168)]);
        let tie = [Some(0.1), Some(0.4), None, Some(0.4)];
        assert_eq!(two_most_common(&tie), [(1, 0.4), (3, 0.4)]);
    }

    /// A histogram shaped like 1120 rpm's (0 contacts most common, then 1): among the touching
    /// pellets 1 is the most common, its share taken of those pellets only; with no touching
    /// pellet, or fewer than two counts above 0, there is no answer.
    #[test]
    fn most_common_touching_leaves_out_the_free_pellets() {
        let h = [Some(0.25), Some(0.3), Some(0.15), Some(0.2), Some(0.1)];
        let ([(mode, share), (next, next_share)], free) = most_common_touching(&h).unwrap();
        assert_eq!((mode, next, free), (1, 3, 0.25));
        assert!((share - 0.4).abs() < 1e-15 && (next_share - 0.2 / 0.75).abs() < 1e-15);
        assert_eq!(most_common_touching(&[Some(1.0), Some(0.0), None]), None);
        assert_eq!(most_common_touching(&[Some(0.5), Some(0.5)]), None);
    }
}
