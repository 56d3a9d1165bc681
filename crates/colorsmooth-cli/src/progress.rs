//! Progress bars on a terminal (hidden otherwise), and the time each pass
//! of a streamed run took (for `--json`).

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

pub(crate) fn progress_bar(total: usize, message: &'static str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total as u64).with_message(message);
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} points, {elapsed_precise} (eta {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar
}

/// The name of a streamed run's pass.
fn pass_name(pass: colorsmooth::Pass) -> &'static str {
    match pass {
        colorsmooth::Pass::Scanning => "scanning",
        colorsmooth::Pass::Bucketing => "bucketing",
        colorsmooth::Pass::Smoothing => "smoothing",
        colorsmooth::Pass::Writing => "writing",
        colorsmooth::Pass::ReadingReference => "reading the reference",
    }
}

/// When each pass of a streamed run started: the passes run one after
/// another, so each took until the next began (the first from the run's
/// start, the last until [`PassClock::durations_ms`] is called).
pub(crate) struct PassClock {
    started: Instant,
    starts: Mutex<Vec<(&'static str, Instant)>>,
}

impl PassClock {
    pub(crate) fn new() -> Self {
        PassClock {
            started: Instant::now(),
            starts: Mutex::new(Vec::new()),
        }
    }

    fn saw(&self, pass: colorsmooth::Pass) {
        let name = pass_name(pass);
        let mut starts = self.starts.lock().unwrap_or_else(|e| e.into_inner());
        if starts.last().is_none_or(|&(last, _)| last != name) {
            let at = if starts.is_empty() {
                self.started
            } else {
                Instant::now()
            };
            starts.push((name, at));
        }
    }

    /// Milliseconds each pass took, by name, in the order they ran.
    pub(crate) fn durations_ms(&self) -> serde_json::Map<String, serde_json::Value> {
        let starts = self.starts.lock().unwrap_or_else(|e| e.into_inner());
        let ends = (starts.iter().skip(1).map(|&(_, at)| at)).chain([Instant::now()]);
        (starts.iter().zip(ends))
            .map(|(&(name, at), end)| (name.to_string(), ((end - at).as_secs_f64() * 1e3).into()))
            .collect()
    }
}

/// A streamed run's progress on `bar` (and `clock`, if timed): the pass as
/// the bar's message, its points done out of its total.
pub(crate) fn pass_progress<'a>(
    bar: &'a ProgressBar,
    clock: Option<&'a PassClock>,
) -> impl Fn(colorsmooth::Pass, u64, u64) + Sync + 'a {
    move |pass, done, total| {
        if let Some(clock) = clock {
            clock.saw(pass);
        }
        bar.set_message(if pass == colorsmooth::Pass::Smoothing {
            "smoothing tiles"
        } else {
            pass_name(pass)
        });
        bar.set_length(total.max(done));
        bar.set_position(done);
    }
}
