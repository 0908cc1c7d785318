//! Throughput from `throughput.csv` (`time_s, exit_kg, crossed_kg_at_0D, …`: cumulative masses,
//! kg): the rates through the exit and each plane against time, and the exit rate's amplitude
//! spectrum with the screw frequency marked ("solids pulsing").

use super::data::{Run, Table};
use super::{Drawn, Fail, save};
use crate::chart::{Curve, LinePlot, Style};
use std::f64::consts::PI;
use std::path::Path;

const FILE: &str = "throughput.csv";
/// Most samples the spectrum uses (the series is coarsened beyond, which averages it).
const MAX_SPECTRUM_SAMPLES: usize = 4096;

/// The cumulative columns: (legend name, column index); the exit first.
fn mass_columns(t: &Table) -> Result<Vec<(String, usize)>, Fail> {
    let mut out = vec![("exit".to_string(), t.index("exit_kg")?)];
    for (k, h) in t.header.iter().enumerate() {
        if let Some(plane) = h.strip_prefix("crossed_kg_at_").and_then(|p| p.strip_suffix('D')) {
            out.push((format!("plane s = {plane} D"), k));
        }
    }
    Ok(out)
}

/// Rates (kg/h) at the interval midpoints from cumulative masses `m` (kg) at times `t` (s),
/// skipping non-finite values and intervals that do not move forward in time.
fn rates(t: &[f64], m: &[f64]) -> Vec<(f64, f64)> {
    let rows: Vec<(f64, f64)> =
        t.iter().zip(m).map(|(a, b)| (*a, *b)).filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
    rows.windows(2)
        .filter(|w| w[1].0 > w[0].0)
        .map(|w| (0.5 * (w[0].0 + w[1].0), (w[1].1 - w[0].1) / (w[1].0 - w[0].0) * 3600.0))
        .collect()
}

/// The steady window [t0, t1] (s): the summary's, else the second half of the times.
fn steady_window(run: &Run, times: &[f64]) -> (f64, f64) {
    let w = run
        .field(&["throughput", "steady_window_s"])
        .and_then(|v| v.as_array())
        .map(|a| (a.first().and_then(|x| x.as_f64()), a.get(1).and_then(|x| x.as_f64())));
    match w {
        Some((Some(a), Some(b))) if b > a => (a, b),
        _ => {
            let (lo, hi) = times
                .iter()
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| (a.min(*t), b.max(*t)));
            (0.5 * (lo + hi), hi)
        }
    }
}

/// Rates through the exit and each plane against time.
pub(crate) fn rates_plot(run: &Run, plots: &Path) -> Result<Drawn, Fail> {
    let t = run.table(FILE)?;
    let time = t.columns(["time_s"])?[0].clone();
    let mut plot = LinePlot::new("throughput through the exit and each plane", "time (s)", "mass flow rate (kg/h)");
    let columns = mass_columns(&t)?;
    for (name, c) in &columns {
        let m: Vec<f64> = t.rows.iter().map(|r| r.get(*c).copied().unwrap_or(f64::NAN)).collect();
        let points = rates(&time, &m);
        let style = if points.len() > 40 { Style::Line } else { Style::LineMarkers };
        plot.curves.push(Curve::new(name.clone(), points).styled(style));
    }
    if plot.curves.iter().all(|c| c.points.is_empty()) {
        return Err(Fail::Skip(format!("{FILE} needs at least two rows with increasing time")));
    }
    save(&plot, plots, "throughput-planes")?;
    let (t0, t1) = steady_window(run, &time);
    let exit: Vec<f64> = t.rows.iter().map(|r| r.get(columns[0].1).copied().unwrap_or(f64::NAN)).collect();
    let inside: Vec<(f64, f64)> =
        time.iter().zip(&exit).map(|(a, b)| (*a, *b)).filter(|p| p.0 >= t0 && p.0 <= t1 && p.1.is_finite()).collect();
    let mean = match (inside.first(), inside.last()) {
        (Some(a), Some(b)) if b.0 > a.0 => format!("{:.3} kg/h", (b.1 - a.1) / (b.0 - a.0) * 3600.0),
        _ => "— (window too short)".into(),
    };
    let darnell = run
        .number(&["throughput", "darnell_mol_kg_per_h"])
        .map_or(String::new(), |v| format!("; Darnell–Mol plug flow {v:.3} kg/h"));
    Ok(Drawn::of(
        vec!["throughput-planes".into()],
        format!("Steady window t = {t0:.3}–{t1:.3} s."),
        format!("mean exit rate over the steady window {mean}{darnell}"),
    ))
}

/// One-sided amplitude spectrum of `values` sampled every `dt` s: (frequency Hz, amplitude)
/// for k = 1 … n/2, the mean removed.
fn amplitude_spectrum(values: &[f64], dt: f64) -> Vec<(f64, f64)> {
    let n = values.len();
    let mean = values.iter().sum::<f64>() / n as f64;
    (1..=n / 2)
        .map(|k| {
            let (mut re, mut im) = (0.0, 0.0);
            for (j, v) in values.iter().enumerate() {
                let a = -2.0 * PI * (j * k % n) as f64 / n as f64;
                re += (v - mean) * a.cos();
                im += (v - mean) * a.sin();
            }
            (k as f64 / (n as f64 * dt), 2.0 * re.hypot(im) / n as f64)
        })
        .collect()
}

/// The exit rate's amplitude spectrum over the steady window.
pub(crate) fn spectrum(run: &Run, plots: &Path) -> Result<Drawn, Fail> {
    let t = run.table(FILE)?;
    let [time, exit] = t.columns(["time_s", "exit_kg"])?;
    let (t0, t1) = steady_window(run, &time);
    let rows: Vec<(f64, f64)> =
        time.iter().zip(&exit).map(|(a, b)| (*a, *b)).filter(|p| p.0 >= t0 && p.0 <= t1 && p.1.is_finite()).collect();
    let stride = rows.len().div_ceil(MAX_SPECTRUM_SAMPLES).max(1);
    let coarse: Vec<(f64, f64)> = rows.iter().step_by(stride).copied().collect();
    let (ts, ms): (Vec<f64>, Vec<f64>) = coarse.into_iter().unzip();
    let r = rates(&ts, &ms);
    if r.len() < 8 {
        return Err(Fail::Skip(format!(
            "{FILE} has {} rate samples in the steady window t = {t0:.3}–{t1:.3} s; a spectrum needs 8",
            r.len()
        )));
    }
    let dt = (r[r.len() - 1].0 - r[0].0) / (r.len() - 1) as f64;
    let spectrum = amplitude_spectrum(&r.iter().map(|p| p.1).collect::<Vec<_>>(), dt);
    let peak = spectrum.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1)).expect("n ≥ 8 gives components");
    let mut plot = LinePlot::new(
        "amplitude spectrum of the exit throughput (steady window)",
        "frequency (Hz)",
        "amplitude (kg/h)",
    );
    plot.curves = vec![Curve::new("exit rate", spectrum.clone()).styled(if spectrum.len() > 40 {
        Style::Line
    } else {
        Style::LineMarkers
    })];
    let screw = run.screw_frequency();
    if let Some(f) = screw {
        plot.markers.push((f, format!("screw {f:.3} Hz")));
        // Show the low harmonics of the screw frequency, where the pulsing lives.
        let nyquist = spectrum.last().map_or(f, |p| p.0);
        plot.x_range = Some(0.0..nyquist.min(8.0 * f).max(1.2 * peak.0.min(nyquist)));
    }
    save(&plot, plots, "throughput-spectrum")?;
    let summary_peak =
        run.number(&["throughput", "spectrum_peak_hz"]).map_or(String::new(), |v| format!(" (summary: {v:.3} Hz)"));
    let screw_text = screw.map_or("screw frequency unknown".into(), |f| format!("screw frequency {f:.3} Hz"));
    Ok(Drawn::of(
        vec!["throughput-spectrum".into()],
        format!("{} samples, Δt = {dt:.4} s, resolution {:.3} Hz.", r.len(), 1.0 / (r.len() as f64 * dt)),
        format!("peak at {:.3} Hz{summary_peak}, amplitude {:.3} kg/h; {screw_text}", peak.0, peak.1),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sine of 3 cycles over the window peaks at bin 3 with its amplitude.
    #[test]
    fn spectrum_finds_a_sine() {
        let n = 64;
        let dt = 0.01;
        let v: Vec<f64> = (0..n).map(|j| 5.0 + 2.0 * (2.0 * PI * 3.0 * j as f64 / n as f64).sin()).collect();
        let s = amplitude_spectrum(&v, dt);
        let peak = s.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        assert!((peak.0 - 3.0 / (n as f64 * dt)).abs() < 1e-9);
        assert!((peak.1 - 2.0).abs() < 1e-9);
    }

    #[test]
    fn rates_from_cumulative_masses() {
        let r = rates(&[0.0, 1.0, 1.0, 3.0], &[0.0, 1.0, 2.0, 3.0]);
        assert_eq!(r, vec![(0.5, 3600.0), (2.0, 1800.0)]);
    }
}
