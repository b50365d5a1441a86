//! Budgets on user-controlled sizes: the largest mesh file read, the largest glTF instancing, the
//! largest eval sample count (samples × repeats per mesh). The CLI sets them once per process from
//! its global options ([`set`]); every load and every eval honours them, and run records carry
//! them. Exceeding one is a clear error before the memory is allocated, never an abort.

use std::sync::atomic::{AtomicU64, Ordering};

use serde::{Deserialize, Serialize};

/// Default of `--max-sample-points`: 16 Mi points (≈ 400 MB per point set of f64 triples).
pub const DEFAULT_MAX_SAMPLE_POINTS: u64 = 1 << 24;

static MAX_SAMPLE_POINTS: AtomicU64 = AtomicU64::new(DEFAULT_MAX_SAMPLE_POINTS);

/// The budgets in force (recorded in `record.json` as `budgets`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Budgets {
    pub max_file_bytes: u64,
    pub max_instanced_faces: u64,
    pub max_sample_points: u64,
}

impl Default for Budgets {
    fn default() -> Self {
        Budgets {
            max_file_bytes: mesh::io::Limits::DEFAULT_MAX_FILE_BYTES,
            max_instanced_faces: mesh::io::Limits::DEFAULT_MAX_INSTANCED_FACES,
            max_sample_points: DEFAULT_MAX_SAMPLE_POINTS,
        }
    }
}

/// Sets the budgets for the rest of the process.
pub fn set(b: Budgets) {
    mesh::io::set_process_limits(mesh::io::Limits { max_file_bytes: b.max_file_bytes, max_instanced_faces: b.max_instanced_faces });
    MAX_SAMPLE_POINTS.store(b.max_sample_points, Ordering::Relaxed);
}

/// The budgets in force.
pub fn current() -> Budgets {
    let l = mesh::io::process_limits();
    Budgets { max_file_bytes: l.max_file_bytes, max_instanced_faces: l.max_instanced_faces, max_sample_points: MAX_SAMPLE_POINTS.load(Ordering::Relaxed) }
}

/// Refuses `samples × repeats` above `--max-sample-points` (each of the ground truth, its noise
/// floor and every prediction holds that many points per mesh).
pub fn check_samples(samples: u64, repeats: u64) -> Result<(), String> {
    let max = MAX_SAMPLE_POINTS.load(Ordering::Relaxed);
    match samples.checked_mul(repeats.max(1)) {
        Some(n) if n <= max => Ok(()),
        _ => Err(format!(
            "samples {samples} × repeats {repeats} exceeds --max-sample-points {max} (raise it if the memory is there: each point set needs 24 bytes per point)"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_budget() {
        assert!(check_samples(1024, 1).is_ok());
        assert!(check_samples(DEFAULT_MAX_SAMPLE_POINTS, 1).is_ok());
        let e = check_samples(4_000_000_000, 1).unwrap_err();
        assert!(e.contains("4000000000") && e.contains("--max-sample-points"), "{e}");
        assert!(check_samples(1024, 100_000_000).is_err());
        assert!(check_samples(u64::MAX, u64::MAX).is_err(), "overflow is refused, not wrapped");
    }
}
