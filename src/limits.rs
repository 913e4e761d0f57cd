//! The memory one request may hold, estimated before anything is allocated or written: a
//! step batch's traces, a sweep's batches, a history's traces through every model, the
//! general transient's snapshots, a field grid across loads. A request over the limit is
//! refused with its estimate and what to lower; the limit is [`DEFAULT_MAX_MEMORY`] unless
//! the caller raises it (`--max-memory GB` on the command line).
//!
//! The estimates are of what the request keeps (its rows, measured bytes a row), not of the
//! solver's working memory, which is small beside them.

use crate::error::{Error, Result};

/// The default limit, bytes (2 GB).
pub const DEFAULT_MAX_MEMORY: f64 = 2e9;

/// Bytes a single-point model's trace keeps a sample (`s`, ρ, F, q: 7 reals), B.
pub const TRACE_SAMPLE_BYTES: f64 = 56.0;
/// Bytes a general-transient trace keeps a sample (s, input, ρ, F, moments, adhesion,
/// iterations), B.
pub const GENERAL_SAMPLE_BYTES: f64 = 92.0;
/// Bytes a step batch keeps a row (measured: the trace and its share of the CSV row), B.
pub const BATCH_ROW_BYTES: f64 = 65.0;
/// Bytes a field point keeps (position, state, deformation, stress), B.
pub const FIELD_POINT_BYTES: f64 = 64.0;

/// Checks a limit given by a user: finite and positive, bytes.
pub fn check_limit(max_memory: f64) -> Result<()> {
    if max_memory.is_finite() && max_memory > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidInput {
            name: "max_memory (bytes)".into(),
            value: max_memory,
            allowed: "a positive number of bytes (the command line's --max-memory: GB)",
        })
    }
}

/// Refuses `what` (its size in words: "12 step heights x 3 models x 10001 samples") when
/// it keeps `bytes` over `max_memory`, saying the estimate and `fewer` (what to lower).
pub fn within(bytes: f64, max_memory: f64, what: &str, fewer: &str) -> Result<()> {
    check_limit(max_memory)?;
    if bytes <= max_memory {
        return Ok(());
    }
    Err(Error::Request(format!(
        "{what}: about {} in memory, over the limit of {} ({fewer}; or raise the limit: \
         --max-memory GB, max_memory (bytes) in Python)",
        gb(bytes),
        gb(max_memory)
    )))
}

/// `bytes` in words: "4.3 GB", "512 MB", "13 kB", "96 bytes".
pub fn gb(bytes: f64) -> String {
    if bytes >= 1e9 {
        format!("{:.1} GB", bytes / 1e9)
    } else if bytes >= 1e6 {
        format!("{:.0} MB", bytes / 1e6)
    } else if bytes >= 1e3 {
        format!("{:.0} kB", bytes / 1e3)
    } else {
        format!("{bytes:.0} bytes")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn over_the_limit_is_refused_with_the_estimate() {
        assert!(within(1e9, 2e9, "x", "fewer").is_ok());
        assert!(within(2e9, 2e9, "x", "fewer").is_ok());
        let m = within(4.34e9, 2e9, "3 rows", "fewer rows")
            .unwrap_err()
            .to_string();
        assert!(
            m.contains("3 rows: about 4.3 GB in memory, over the limit of 2.0 GB"),
            "{m}"
        );
        assert!(
            m.contains("fewer rows") && m.contains("--max-memory"),
            "{m}"
        );
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let m = within(1.0, bad, "x", "y").unwrap_err().to_string();
            assert!(m.contains("max_memory"), "{m}");
        }
        assert_eq!(gb(5e8), "500 MB");
        assert_eq!(gb(13_065.0), "13 kB");
        assert_eq!(gb(96.0), "96 bytes");
    }
}
