//! The tool's progress bar ([`indicatif`]): on stderr, drawn only when stderr is a terminal
//! (indicatif hides it otherwise) and `--quiet` is off, redrawn a few times a second, and
//! erased when the run ends, so scripts and the one-line error contract see nothing of it.

use std::borrow::Cow;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How often the bar is redrawn (and its text built), at most.
pub const INTERVAL: Duration = Duration::from_millis(250);

/// How often a spinner turns.
const SPIN: Duration = Duration::from_millis(120);

/// Steps of the bar from empty to full.
const STEPS: u64 = 1000;

/// A progress bar, or nothing when hidden.
pub struct Progress {
    bar: ProgressBar,
    last: Option<Instant>,
    /// Whether the bar shows a fraction (else a message alone).
    measured: Option<bool>,
}

impl Progress {
    /// On stderr when it is a terminal and `quiet` is off.
    pub fn stderr(quiet: bool) -> Self {
        Self::to(if quiet {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr_with_hz(4)
        })
    }

    /// On `target`.
    pub fn to(target: ProgressDrawTarget) -> Self {
        Self {
            bar: ProgressBar::with_draw_target(Some(STEPS), target),
            last: None,
            measured: None,
        }
    }

    /// Shows `done` (a fraction, or `None` for work without a measure: a message alone)
    /// and `line()`, unless the bar was updated less than [`INTERVAL`] ago or is hidden (the
    /// text is only built when shown).
    pub fn update(&mut self, done: Option<f32>, line: impl FnOnce() -> String) {
        if self.bar.is_hidden() {
            return;
        }
        let now = Instant::now();
        if self.last.is_some_and(|t| now.duration_since(t) < INTERVAL) {
            return;
        }
        self.last = Some(now);
        if self.measured != Some(done.is_some()) {
            self.measured = Some(done.is_some());
            let template = if done.is_some() {
                "[{bar:30}] {percent:>3}% {msg}"
            } else {
                "{spinner} {msg}"
            };
            if let Ok(style) = ProgressStyle::with_template(template) {
                self.bar.set_style(style.progress_chars("#>-"));
            }
            // A spinner turns by itself through work that reports nothing (a surface build).
            if done.is_some() {
                self.bar.disable_steady_tick();
            } else {
                self.bar.enable_steady_tick(SPIN);
            }
        }
        if let Some(done) = done {
            let done = if done.is_finite() {
                done.clamp(0.0, 1.0)
            } else {
                0.0
            };
            self.bar.set_position((done * STEPS as f32).round() as u64);
        }
        self.bar.set_message(Cow::Owned(line()));
    }

    /// Erases the bar (before the tool's last words: a warning, an error, nothing).
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.finish();
    }
}

#[cfg(test)]
mod tests {
    use indicatif::InMemoryTerm;

    use super::*;

    #[test]
    fn the_bar_shows_the_fraction_and_line_is_rate_limited_and_erased() {
        let term = InMemoryTerm::new(4, 100);
        let mut p = Progress::to(ProgressDrawTarget::term_like(Box::new(term.clone())));
        p.update(Some(0.42), || "t = 1.0 s".into());
        let shown = term.contents();
        assert!(shown.contains(" 42% t = 1.0 s"), "{shown:?}");
        assert!(shown.contains("[############>"), "{shown:?}");
        // Within the interval: not shown, and the text is not even built.
        p.update(Some(0.5), || unreachable!("built while rate-limited"));
        p.finish();
        assert_eq!(term.contents().trim(), "");
    }

    #[test]
    fn work_without_a_measure_shows_its_message() {
        let term = InMemoryTerm::new(4, 100);
        let mut p = Progress::to(ProgressDrawTarget::term_like(Box::new(term.clone())));
        p.update(None, || "building the surface".into());
        let shown = term.contents();
        assert!(shown.contains("building the surface"), "{shown:?}");
        assert!(!shown.contains('%'), "{shown:?}");
    }

    #[test]
    fn a_quiet_bar_builds_and_writes_nothing() {
        let mut p = Progress::stderr(true);
        p.update(Some(0.5), || unreachable!("built while hidden"));
    }
}
