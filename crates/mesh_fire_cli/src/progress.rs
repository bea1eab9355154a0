//! A progress line for long runs: on a terminal only, on stderr, rewritten in place at most
//! a few times a second and erased when the run ends, so scripts (stderr not a terminal)
//! and the one-line error contract see nothing of it.

use std::io::Write;
use std::time::{Duration, Instant};

/// How often the line is rewritten, at most.
pub const INTERVAL: Duration = Duration::from_millis(250);

/// A progress line on `out` (stderr in the tool), or nothing when disabled.
pub struct Progress<W: Write> {
    out: Option<W>,
    last: Option<Instant>,
    shown: bool,
}

impl Progress<std::io::Stderr> {
    /// On stderr when it is a terminal and `quiet` is off.
    pub fn stderr(quiet: bool) -> Self {
        use std::io::IsTerminal;
        let err = std::io::stderr();
        let on = !quiet && err.is_terminal();
        Self::to(on.then_some(err))
    }
}

impl<W: Write> Progress<W> {
    /// On `out`, or nowhere.
    pub fn to(out: Option<W>) -> Self {
        Self {
            out,
            last: None,
            shown: false,
        }
    }

    /// Shows `line()` unless the line was rewritten less than [`INTERVAL`] ago (the text is
    /// only built when shown).
    pub fn update(&mut self, line: impl FnOnce() -> String) {
        let Some(out) = self.out.as_mut() else {
            return;
        };
        let now = Instant::now();
        if self.last.is_some_and(|t| now.duration_since(t) < INTERVAL) {
            return;
        }
        self.last = Some(now);
        // Carriage return, the text, erase to the end of the line.
        let _ = write!(out, "\r{}\x1b[K", line());
        let _ = out.flush();
        self.shown = true;
    }

    /// Erases the line (before the tool's last words: a warning, an error, nothing).
    pub fn finish(&mut self) {
        if let Some(out) = self.out.as_mut()
            && self.shown
        {
            let _ = write!(out, "\r\x1b[K");
            let _ = out.flush();
            self.shown = false;
        }
    }

    /// The writer back (tests).
    pub fn into_inner(mut self) -> Option<W> {
        self.finish();
        self.out.take()
    }
}

impl<W: Write> Drop for Progress<W> {
    fn drop(&mut self) {
        self.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_rate_limited_and_erased_at_the_end() {
        let mut p = Progress::to(Some(Vec::new()));
        p.update(|| "t = 1.0 s".into());
        // Within the interval: not shown, and the text is not even built.
        p.update(|| unreachable!("built while rate-limited"));
        let text = String::from_utf8(p.into_inner().unwrap()).unwrap();
        assert_eq!(text, "\rt = 1.0 s\x1b[K\r\x1b[K");
    }

    #[test]
    fn a_disabled_line_writes_nothing() {
        let mut p: Progress<Vec<u8>> = Progress::to(None);
        p.update(|| unreachable!("built while disabled"));
        assert!(p.into_inner().is_none());
    }
}
