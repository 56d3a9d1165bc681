//! `smooth --memory SIZE`: a run within a memory budget
//! ([`colorsmooth::smooth_within_budget`]) with its temporary folder and
//! output kept safe — both removed on an error or Ctrl-C, the output
//! renamed into place only once it is complete.

use std::path::{Path, PathBuf};
use std::time::Instant;

use colorsmooth::{Error, MemoryBudget, Result, SmoothOptions, smooth_within_budget};
use serde_json::json;

use crate::cli::{
    Finished, SmoothArgs, ms, pass_progress, progress_bar, report_smoothing, set_scratch,
    write_file_atomically,
};

pub(crate) fn smooth_within(
    a: &SmoothArgs,
    options: &SmoothOptions,
    bytes: u64,
    started: Instant,
) -> Result<()> {
    let folder = |p: &Path| match p.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let pid = std::process::id();
    let scratch = (a.temp_dir.clone())
        .unwrap_or_else(|| folder(&a.output))
        .join(format!(".colorsmooth-tiles-{pid}"));
    set_scratch(Some(scratch.clone()));
    let bar = progress_bar(0, "scanning");
    let progress = pass_progress(&bar);
    let mut report = None;
    let written = std::fs::create_dir_all(&scratch)
        .map_err(Error::io(&scratch))
        .and_then(|()| {
            write_file_atomically(&a.output, |out| {
                let budget = MemoryBudget {
                    bytes,
                    tile_size: a.tile_size,
                    temp_dir: scratch.clone(),
                };
                report = Some(smooth_within_budget(
                    &a.input, out, options, &budget, &progress,
                )?);
                Ok(())
            })
        });
    bar.finish_and_clear();
    let _ = std::fs::remove_dir_all(&scratch);
    set_scratch(None);
    written?;
    let Some(report) = report else {
        return Ok(());
    };
    report_smoothing(
        a,
        options,
        &Finished {
            stats: &report.stats,
            mean_radius: report.mean_radius,
            mean_entropy: report.mean_entropy,
            read_ms: None,
            write_ms: None,
            format: report.encoding,
            started,
            budget: Some(json!({
                "budget_bytes": bytes,
                "tile_size": report.tile_size,
                "tiles": report.tiles,
                "bucketing_passes": report.groups,
                "largest_tile_points": report.largest_tile,
                "planned_peak_bytes": report.planned_bytes,
                "temp_disk_bytes": report.temp_bytes,
                "total_ms": ms(started),
            })),
        },
    );
    Ok(())
}
