//! A progress bar with ETA on stderr, redrawn at most ten times a second.

use std::io::Write;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// A progress bar.
pub struct Progress {
    label: String,
    start: Instant,
    last: Mutex<Option<Instant>>,
    enabled: bool,
}

fn fmt_duration(d: Duration) -> String {
    let s = d.as_secs();
    if s >= 3600 {
        format!("{}h{:02}m", s / 3600, (s % 3600) / 60)
    } else if s >= 60 {
        format!("{}m{:02}s", s / 60, s % 60)
    } else {
        format!("{:.1}s", d.as_secs_f64())
    }
}

impl Progress {
    /// A bar labelled `label`; silent when `enabled` is false.
    pub fn new(label: &str, enabled: bool) -> Self {
        Self {
            label: label.to_string(),
            start: Instant::now(),
            last: Mutex::new(None),
            enabled,
        }
    }

    /// Reports `done` of `total`.
    pub fn update(&self, done: usize, total: usize) {
        if !self.enabled {
            return;
        }
        let now = Instant::now();
        let Ok(mut last) = self.last.lock() else {
            return;
        };
        if done < total && last.is_some_and(|t| now - t < Duration::from_millis(100)) {
            return;
        }
        *last = Some(now);
        let frac = done as f64 / total.max(1) as f64;
        let elapsed = now - self.start;
        let eta = if frac > 0.0 {
            elapsed.mul_f64((1.0 - frac) / frac)
        } else {
            Duration::ZERO
        };
        let width = 30;
        let filled = (frac * width as f64) as usize;
        let bar: String = "#".repeat(filled) + &"-".repeat(width - filled);
        let mut err = std::io::stderr().lock();
        let _ = write!(
            err,
            "\r{} [{bar}] {:5.1}% elapsed {} ETA {}   ",
            self.label,
            100.0 * frac,
            fmt_duration(elapsed),
            fmt_duration(eta)
        );
        if done >= total {
            let _ = writeln!(err);
        }
        let _ = err.flush();
    }

    /// A one-line status `message` with the fraction done and the ETA of the whole job.
    pub fn status(&self, message: &str, frac: f64) {
        if !self.enabled {
            return;
        }
        let now = Instant::now();
        let Ok(mut last) = self.last.lock() else {
            return;
        };
        if last.is_some_and(|t| now - t < Duration::from_millis(100)) {
            return;
        }
        *last = Some(now);
        let elapsed = now - self.start;
        let eta = if frac > 0.0 {
            fmt_duration(elapsed.mul_f64((1.0 - frac).max(0.0) / frac))
        } else {
            "?".into()
        };
        let mut err = std::io::stderr().lock();
        let _ = write!(
            err,
            "\r\x1b[2K{} {:5.1}% elapsed {} ETA {}: {message}",
            self.label,
            100.0 * frac.clamp(0.0, 1.0),
            fmt_duration(elapsed),
            eta
        );
        let _ = err.flush();
    }

    /// Ends a status line.
    pub fn finish(&self) {
        if self.enabled {
            eprintln!();
        }
    }
}
