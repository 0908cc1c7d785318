//! `manifest.json`: what produced an output folder.

use crate::scenario::Scenario;
use serde::Serialize;

/// Provenance of a run.
#[derive(Clone, Debug, Serialize)]
pub struct Manifest {
    pub version: String,
    /// Git commit the binary was built from, when known.
    pub git_commit: Option<String>,
    pub scenario_file: String,
    /// The scenario as run, after `--set` overrides.
    pub scenario: String,
    /// CRC-32 of the scenario text (hex).
    pub scenario_hash: String,
    pub seed: u64,
    pub threads: usize,
    pub host: String,
    /// Start and end, seconds since the Unix epoch and UTC.
    pub start_unix: u64,
    pub end_unix: u64,
    pub start_utc: String,
    pub end_utc: String,
}

impl Manifest {
    pub fn new(scenario: &Scenario, threads: usize, start: u64, end: u64) -> Self {
        Self {
            version: env!("CARGO_PKG_VERSION").to_string(),
            git_commit: option_env!("SCREWDEM_GIT_COMMIT").map(str::to_string),
            scenario_file: scenario.file.clone(),
            scenario: scenario.source_text.clone(),
            scenario_hash: format!("{:08x}", crc32fast::hash(scenario.source_text.as_bytes())),
            seed: scenario.seed,
            threads,
            host: std::fs::read_to_string("/etc/hostname")
                .map(|s| s.trim().to_string())
                .or_else(|_| std::env::var("HOSTNAME"))
                .unwrap_or_else(|_| "unknown".into()),
            start_unix: start,
            end_unix: end,
            start_utc: utc(start),
            end_utc: utc(end),
        }
    }
}

/// ISO 8601 UTC text of a Unix time (civil-from-days, proleptic Gregorian).
pub fn utc(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem % 3600 / 60, rem % 60)
}

#[cfg(test)]
mod tests {
    /// Known instants: the epoch, a leap day, and 2026-12-13 20:12:08.
    #[test]
    fn utc_formats_known_instants() {
        assert_eq!(super::utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(super::utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(super::utc(1_797_192_728), "2026-12-13T20:12:08Z");
    }
}
