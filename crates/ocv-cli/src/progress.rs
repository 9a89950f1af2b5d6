//! A progress bar with ETA on stderr, redrawn at most ten times a second.

use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// A progress bar. On a terminal it redraws one line; when stderr is a file or a pipe (a
/// log) it writes a plain line at each tenth (and at least every 30 s) instead, with no
/// carriage returns or escape codes. The fraction `update` shows never goes backwards
/// (updates from worker threads can arrive out of order); `status` shows the fraction of
/// its message's phase.
pub struct Progress {
    label: String,
    start: Instant,
    state: Mutex<State>,
    enabled: bool,
    terminal: bool,
}

struct State {
    /// When the line was last drawn.
    last: Option<Instant>,
    /// The largest fraction shown so far.
    shown: f64,
    /// The last tenth written (logs only; `None` before the first line).
    tenths: Option<u32>,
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
            state: Mutex::new(State {
                last: None,
                shown: 0.0,
                tenths: None,
            }),
            enabled,
            terminal: std::io::stderr().is_terminal(),
        }
    }

    /// For a log: writes a plain line at the start, when `frac` reaches a new tenth, once
    /// at the end, and at least every 30 s while there is news (a long job's fraction
    /// can stay in one tenth for minutes).
    /// `phases`: the fraction is of the message's phase (status lines), so a line is also
    /// due when it falls back at the start of a new phase.
    fn log_line(&self, state: &mut State, frac: f64, message: &str, phases: bool) {
        // The end is tenth 10 (a fraction just under 1 stays in tenth 9).
        let tenths = (frac * 10.0).floor().min(10.0) as u32;
        let now = Instant::now();
        let stale = state
            .last
            .is_some_and(|t| now - t >= Duration::from_secs(30));
        let seen = if phases {
            state.tenths == Some(tenths)
        } else {
            state.tenths.is_some_and(|t| tenths <= t)
        };
        if seen && !stale {
            return;
        }
        state.tenths = Some(tenths);
        state.last = Some(now);
        let elapsed = Instant::now() - self.start;
        let eta = if frac > 0.0 {
            fmt_duration(elapsed.mul_f64((1.0 - frac).max(0.0) / frac))
        } else {
            "?".into()
        };
        let sep = if message.is_empty() { "" } else { ": " };
        eprintln!(
            "{} {:5.1}% elapsed {} ETA {eta}{sep}{message}",
            self.label,
            100.0 * frac,
            fmt_duration(elapsed)
        );
    }

    /// Reports `done` of `total`.
    pub fn update(&self, done: usize, total: usize) {
        if !self.enabled {
            return;
        }
        let now = Instant::now();
        let Ok(mut state) = self.state.lock() else {
            return;
        };
        let frac = (done as f64 / total.max(1) as f64).max(state.shown);
        state.shown = frac;
        if !self.terminal {
            self.log_line(&mut state, frac, "", false);
            return;
        }
        if done < total
            && state
                .last
                .is_some_and(|t| now - t < Duration::from_millis(100))
        {
            return;
        }
        state.last = Some(now);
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
        let Ok(mut state) = self.state.lock() else {
            return;
        };
        // The fraction is of the message's phase (a new phase starts again at 0), so it is
        // shown as given, not kept monotone as `update`'s is.
        let frac = frac.clamp(0.0, 1.0);
        if !self.terminal {
            self.log_line(&mut state, frac, message, true);
            return;
        }
        if state
            .last
            .is_some_and(|t| now - t < Duration::from_millis(100))
        {
            return;
        }
        state.last = Some(now);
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
        if self.enabled && self.terminal {
            eprintln!();
        }
    }
}
