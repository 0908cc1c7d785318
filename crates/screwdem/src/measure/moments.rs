//! Running mean and standard deviation (Welford's algorithm), for probe bins.

use serde::{Deserialize, Serialize};

/// Count, mean and sum of squared deviations of the values added so far.
///
/// `add` updates mean ← mean + (x − mean)/n and M₂ ← M₂ + (x − mean_old)(x − mean_new), which
/// stays accurate where Σx² − n·mean² would cancel. The order of additions fixes the result to
/// the last bit, so a probe that adds in particle order is deterministic.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Moments {
    pub count: u64,
    pub mean: f64,
    m2: f64,
}

impl Moments {
    /// Adds one value.
    pub fn add(&mut self, x: f64) {
        self.count += 1;
        let delta = x - self.mean;
        self.mean += delta / self.count as f64;
        self.m2 += delta * (x - self.mean);
    }

    /// The mean, `None` before the first value.
    pub fn mean(&self) -> Option<f64> {
        (self.count > 0).then_some(self.mean)
    }

    /// The population standard deviation √(M₂/n), `None` before the first value.
    pub fn std(&self) -> Option<f64> {
        (self.count > 0).then(|| (self.m2 / self.count as f64).max(0.0).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::Moments;

    #[test]
    fn matches_two_pass_mean_and_std() {
        let values: Vec<f64> = (0..1000).map(|k| 1e6 + ((k * 7919) % 1000) as f64 * 1e-3).collect();
        let mut m = Moments::default();
        values.iter().for_each(|&x| m.add(x));
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let var = values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / values.len() as f64;
        assert_eq!(m.count, 1000);
        assert!((m.mean().unwrap() - mean).abs() < 1e-9);
        assert!((m.std().unwrap() / var.sqrt() - 1.0).abs() < 1e-9);
        assert_eq!(Moments::default().mean(), None);
        assert_eq!(Moments::default().std(), None);
    }
}
