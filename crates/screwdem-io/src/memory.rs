//! Resident memory of this process, for the summary: read from `/proc/self/status` (Linux); on
//! other systems, or when the file cannot be read, the figures are `None` (`null`).

use serde::Serialize;

/// Resident memory figures of a run (bytes).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Memory {
    /// Resident set right after the time-step loop (`VmRSS`), before the final checkpoint and
    /// outputs: the state and the workspace of the last step.
    pub resident_bytes_after_loop: Option<u64>,
    /// Highest resident set of the process so far (`VmHWM`), checkpoints and outputs included.
    pub peak_resident_bytes: Option<u64>,
    /// `resident_bytes_after_loop` per particle in the system.
    pub bytes_per_particle_after_loop: Option<f64>,
}

/// The value of `key` (`VmRSS`, `VmHWM`, …) in `/proc/self/status`, in bytes.
pub fn status_bytes(key: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    parse_status(&status, key)
}

/// The value of a `Key:   1234 kB` line, in bytes.
fn parse_status(status: &str, key: &str) -> Option<u64> {
    let line = status.lines().find(|l| l.split(':').next() == Some(key))?;
    let mut fields = line.split(':').nth(1)?.split_whitespace();
    let value: u64 = fields.next()?.parse().ok()?;
    match fields.next() {
        Some("kB") => Some(value * 1024),
        None => Some(value),
        Some(_) => None,
    }
}

#[cfg(test)]
mod tests {
    use super::parse_status;

    #[test]
    fn parses_kilobyte_lines() {
        let status = "Name:\tscrewdem\nVmHWM:\t  204800 kB\nVmRSS:\t  102400 kB\nThreads:\t2\n";
        assert_eq!(parse_status(status, "VmRSS"), Some(102_400 * 1024));
        assert_eq!(parse_status(status, "VmHWM"), Some(204_800 * 1024));
        assert_eq!(parse_status(status, "Threads"), Some(2));
        assert_eq!(parse_status(status, "VmSwap"), None);
        assert_eq!(parse_status(status, "Name"), None);
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn reads_this_process() {
        let rss = super::status_bytes("VmRSS").expect("Linux has /proc/self/status");
        let peak = super::status_bytes("VmHWM").expect("Linux has /proc/self/status");
        assert!(rss > 0 && peak >= rss, "rss {rss}, peak {peak}");
    }
}
