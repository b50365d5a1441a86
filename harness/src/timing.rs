//! What every benchmark row and bench JSON shares: min / median / max of a set of measurements,
//! the machine they were taken on, and the process's peak memory.

use std::time::Duration;

/// Peak resident set size of this process in kB (`VmHWM` of /proc/self/status; `None` off Linux).
pub fn peak_rss_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Minimum, median and maximum of a set of measurements (every bench row reports all three).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Stats {
    pub min: f64,
    pub median: f64,
    pub max: f64,
}

impl Stats {
    /// Of a non-empty list (an empty one gives zeros); NaNs sort last.
    pub fn of(mut v: Vec<f64>) -> Stats {
        if v.is_empty() {
            return Stats::default();
        }
        v.sort_by(f64::total_cmp);
        Stats { min: v[0], median: v[v.len() / 2], max: v[v.len() - 1] }
    }
    /// Durations in milliseconds.
    pub fn of_ms(v: &[Duration]) -> Stats {
        Stats::of(v.iter().map(|d| d.as_secs_f64() * 1e3).collect())
    }
    /// `median (min–max)` with `prec` decimals.
    pub fn cell(&self, prec: usize) -> String {
        format!("{:.prec$} ({:.prec$}–{:.prec$})", self.median, self.min, self.max)
    }
}

/// What the machine was doing: cores, load average, CPU model, OS (for the JSON outputs).
pub fn machine() -> serde_json::Value {
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| t.lines().find(|l| l.starts_with("model name")).and_then(|l| l.split(':').nth(1)).map(|s| s.trim().to_string()));
    serde_json::json!({
        "cores": rayon::current_num_threads(),
        "load_average": load.split_whitespace().take(3).collect::<Vec<_>>().join(" "),
        "cpu": cpu,
        "os": std::env::consts::OS,
    })
}
