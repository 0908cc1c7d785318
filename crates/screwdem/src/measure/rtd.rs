//! Cumulative residence time distributions (paper §3.4, eq. 25).
//!
//! N_T tracers are tagged at t = 0; tracer k first crosses a plane at t_k. Sorted by time, the
//! cumulative distribution is F(t_i) = F(t_{i−1}) + N_i/N_T (N_i tracers crossing at t_i),
//! plotted against the normalised time λ = t/t̄ with t̄ the mean residence time. References:
//! plug flow, F = 0 for λ < 1 and 1 from λ = 1; a perfectly mixed vessel, F = 1 − e^{−λ}.

/// A cumulative residence time distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct Rtd {
    /// Mean residence time t̄ (s).
    pub mean: f64,
    /// Sorted residence times t_i (s).
    pub times: Vec<f64>,
    /// λ_i = t_i/t̄.
    pub lambda: Vec<f64>,
    /// F(t_i), rising to 1 at the last tracer.
    pub cumulative: Vec<f64>,
}

/// The distribution of the residence times of the tracers that crossed (N_T = their number);
/// `None` when none crossed or the mean is not positive.
pub fn cumulative_rtd(residence_times: &[f64]) -> Option<Rtd> {
    if residence_times.is_empty() {
        return None;
    }
    let mut times = residence_times.to_vec();
    times.sort_by(f64::total_cmp);
    let n = times.len() as f64;
    let mean = times.iter().sum::<f64>() / n;
    if !(mean > 0.0 && mean.is_finite()) {
        return None;
    }
    let lambda = times.iter().map(|t| t / mean).collect();
    let cumulative = (1..=times.len()).map(|k| k as f64 / n).collect();
    Some(Rtd { mean, times, lambda, cumulative })
}

/// F(λ) of a perfectly mixed vessel, 1 − e^{−λ}.
pub fn perfect_mixing(lambda: f64) -> f64 {
    1.0 - (-lambda).exp()
}

/// F(λ) of plug flow: 0 before λ = 1, 1 from it.
pub fn plug_flow(lambda: f64) -> f64 {
    if lambda < 1.0 { 0.0 } else { 1.0 }
}

/// Largest gap between an empirical distribution and a reference F(λ), checked at the top of
/// each step against F(λ) and at its foot against F just below λ (the Kolmogorov–Smirnov
/// distance).
pub fn distance_to(rtd: &Rtd, reference: impl Fn(f64) -> f64) -> f64 {
    let (lambda, f) = (&rtd.lambda, &rtd.cumulative);
    let mut below = 0.0;
    let mut worst: f64 = 0.0;
    for i in 0..lambda.len() {
        // Tracers with equal times make one step: check its foot at the first, its top at the last.
        if i == 0 || lambda[i - 1] < lambda[i] {
            worst = worst.max((reference(lambda[i] * (1.0 - 1e-12)) - below).abs());
        }
        if i + 1 == lambda.len() || lambda[i + 1] > lambda[i] {
            worst = worst.max((reference(lambda[i]) - f[i]).abs());
            below = f[i];
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_plug_is_a_step_at_one() {
        let rtd = cumulative_rtd(&[2.5; 400]).unwrap();
        assert_eq!(rtd.mean, 2.5);
        assert!(rtd.lambda.iter().all(|&l| l == 1.0));
        assert_eq!(*rtd.cumulative.last().unwrap(), 1.0);
        assert!(distance_to(&rtd, plug_flow) < 1e-12);
        assert!((distance_to(&rtd, perfect_mixing) - perfect_mixing(1.0)).abs() < 1e-12);
    }

    /// Residence times at the quantiles of an exponential distribution, t = −τ ln(1 − q), are
    /// a well-mixed exit: F follows 1 − e^{−λ} to within 1/N.
    #[test]
    fn well_mixed_exit_follows_the_exponential() {
        let (n, tau) = (2000, 3.0);
        let times: Vec<f64> = (0..n).map(|k| -tau * (1.0 - (k as f64 + 0.5) / n as f64).ln()).collect();
        let rtd = cumulative_rtd(&times).unwrap();
        assert!((rtd.mean / tau - 1.0).abs() < 5e-3, "mean {}", rtd.mean);
        let d = distance_to(&rtd, perfect_mixing);
        assert!(d < 4e-3, "KS distance to 1 − e^−λ: {d}");
        assert!(distance_to(&rtd, plug_flow) > 0.5);
    }

    #[test]
    fn nothing_crossed_has_no_distribution() {
        assert_eq!(cumulative_rtd(&[]), None);
        assert_eq!(cumulative_rtd(&[0.0, 0.0]), None);
    }
}
