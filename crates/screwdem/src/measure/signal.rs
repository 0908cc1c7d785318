//! Time-series statistics: mean and standard deviation over a window, and the dominant
//! frequency by a discrete Fourier transform.

use std::f64::consts::PI;

/// Mean and (population) standard deviation of `values`, or `None` when empty.
pub fn mean_std(values: &[f64]) -> Option<(f64, f64)> {
    if values.is_empty() {
        return None;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    Some((mean, var.sqrt()))
}

/// Amplitude spectrum |X_k|·2/n of a signal sampled every `interval` seconds, mean removed, for
/// frequencies k/(n·interval), k = 1..n/2: (frequency Hz, amplitude).
pub fn spectrum(values: &[f64], interval: f64) -> Vec<(f64, f64)> {
    let n = values.len();
    let Some((mean, _)) = mean_std(values) else { return Vec::new() };
    (1..=n / 2)
        .map(|k| {
            let (mut re, mut im) = (0.0, 0.0);
            for (j, v) in values.iter().enumerate() {
                let phase = 2.0 * PI * (k * j) as f64 / n as f64;
                re += (v - mean) * phase.cos();
                im -= (v - mean) * phase.sin();
            }
            (k as f64 / (n as f64 * interval), 2.0 * (re * re + im * im).sqrt() / n as f64)
        })
        .collect()
}

/// The frequency (Hz) of the largest amplitude in [`spectrum`], or `None` for fewer than four
/// samples or a constant signal.
pub fn dominant_frequency(values: &[f64], interval: f64) -> Option<f64> {
    if values.len() < 4 {
        return None;
    }
    let s = spectrum(values, interval);
    let (f, a) = s.iter().copied().fold((0.0, 0.0), |best, x| if x.1 > best.1 { x } else { best });
    (a > 0.0).then_some(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1.667 Hz sine (100 rpm) on an offset, sampled 10 times per revolution for 12
    /// revolutions, plus a weaker 5 Hz tone: the peak is at 1.667 Hz with amplitude 0.3.
    #[test]
    fn spectrum_finds_a_known_frequency() {
        let f = 100.0 / 60.0;
        let dt = 1.0 / (10.0 * f);
        let x: Vec<f64> = (0..120)
            .map(|j| {
                let t = j as f64 * dt;
                2.0 + 0.3 * (2.0 * PI * f * t).sin() + 0.1 * (2.0 * PI * 5.0 * t).cos()
            })
            .collect();
        let peak = dominant_frequency(&x, dt).unwrap();
        assert!((peak - f).abs() < 1e-9, "peak at {peak} Hz");
        let amp = spectrum(&x, dt).iter().find(|(fr, _)| (fr - f).abs() < 1e-9).unwrap().1;
        assert!((amp - 0.3).abs() < 1e-9, "amplitude {amp}");
        assert_eq!(dominant_frequency(&[1.0; 10], dt), None);
    }

    /// Mean and standard deviation of a known set.
    #[test]
    fn mean_and_std() {
        let (m, s) = mean_std(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        assert_eq!((m, s), (5.0, 2.0));
    }
}
