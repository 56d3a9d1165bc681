//! Progress bars on a terminal (hidden otherwise).

use std::io::IsTerminal;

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

/// A streamed run's progress on `bar`: the pass as its message, its
/// points done out of its total.
pub(crate) fn pass_progress(bar: &ProgressBar) -> impl Fn(colorsmooth::Pass, u64, u64) + Sync + '_ {
    move |pass, done, total| {
        bar.set_message(match pass {
            colorsmooth::Pass::Scanning => "scanning",
            colorsmooth::Pass::Bucketing => "bucketing",
            colorsmooth::Pass::Smoothing => "smoothing tiles",
            colorsmooth::Pass::Writing => "writing",
        });
        bar.set_length(total.max(done));
        bar.set_position(done);
    }
}
