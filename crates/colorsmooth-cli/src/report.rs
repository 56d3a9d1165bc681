//! What a smoothing run prints: a line, or with --json one object.

use std::time::Instant;

use colorsmooth::{Encoding, IndexKind, SmoothOptions};
use serde_json::{Value, json};

use std::path::Path;

pub(crate) fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

/// What was asked of a smoothing run besides its options.
pub(crate) struct Invocation<'a> {
    pub(crate) input: &'a Path,
    pub(crate) output: &'a Path,
    /// Print one JSON object instead of a line.
    pub(crate) json: bool,
    pub(crate) tile_size: Option<f64>,
    pub(crate) index: IndexKind,
}

/// What a smoothing run reports, whichever way it ran.
pub(crate) struct Finished<'a> {
    pub(crate) asked: Invocation<'a>,
    pub(crate) stats: &'a colorsmooth::SmoothStats,
    pub(crate) mean_radius: Option<f64>,
    pub(crate) mean_entropy: Option<f64>,
    /// Reading and writing, when they are passes of their own (not within
    /// a run within a memory budget, which streams them with the tiles).
    pub(crate) read_ms: Option<f64>,
    pub(crate) write_ms: Option<f64>,
    pub(crate) format: Encoding,
    pub(crate) started: Instant,
    /// A run within a memory budget: its tiles, memory and disk.
    pub(crate) budget: Option<Value>,
    /// The cloud's positions, when held (a whole run): what a radius that
    /// finds no neighbours is compared with.
    pub(crate) positions: Option<&'a [[f32; 3]]>,
    /// A run within a budget's proposal of a radius, from its scan's
    /// density grid (no positions held).
    pub(crate) proposed_radius: Option<f64>,
}

/// A neighbourhood holding fewer points than this on average (itself
/// included) has next to nothing to average: the radius is below the
/// cloud's spacing (a lidar file at the default Kinect-scale radius).
const FEW_NEIGHBOURS: f64 = 2.0;

/// On the error stream, a note when the radius left the points of a run
/// (its `stats`) next to no neighbours, with a radius that would give ten:
/// from the cloud's `positions` if held, else a streamed run's `proposed`.
pub(crate) fn note_few_neighbours(
    options: &SmoothOptions,
    s: &colorsmooth::SmoothStats,
    positions: Option<&[[f32; 3]]>,
    proposed: Option<f64>,
) {
    let mean_neighbours = s.neighbors_visited as f64 / s.valid.max(1) as f64;
    if options.filter == colorsmooth::Filter::Lattice
        || s.valid <= 1
        || mean_neighbours >= FEW_NEIGHBOURS
    {
        return;
    }
    let extent = positions
        .and_then(|p| colorsmooth::radius_for_neighbours(p, 10.0))
        .map(|r| (r, "were they spread evenly over the cloud's x-y extent"));
    let density = proposed.map(|r| (r, "by the scan's density grid"));
    let hint = (extent.or(density))
        .map(|(r, basis)| format!(" (about --radius {r:.2} gives a point ten neighbours, {basis})"))
        .unwrap_or_default();
    eprintln!(
        "colorsmooth: at r = {} a point's neighbourhood holds {mean_neighbours:.2} points on average, itself included: there is next to nothing to average. The points are farther apart than the radius: raise --radius, in the file's unit{hint}.",
        options.radius
    );
}

/// Prints the run's line, or with --json its JSON object; on the error
/// stream, a note when the radius left the points next to no neighbours.
pub(crate) fn report_smoothing(options: &SmoothOptions, f: &Finished) {
    let s = f.stats;
    note_few_neighbours(options, s, f.positions, f.proposed_radius);
    let mean_neighbours = s.neighbors_visited as f64 / s.valid.max(1) as f64;
    if f.asked.json {
        // The smoothing options by the core's table, and how the run ran.
        let mut parameters = options.to_json();
        parameters.extend([
            (
                "sigma_s_default_per_radius".into(),
                json!(colorsmooth::default_sigma_s(options.filter, 1.0)),
            ),
            ("tile_size".into(), json!(f.asked.tile_size)),
            ("threads".into(), json!(rayon::current_num_threads())),
            ("format".into(), json!(f.format.name())),
            (
                "index".into(),
                json!(match f.asked.index {
                    IndexKind::Grid => "grid",
                    IndexKind::KdTree => "kdtree",
                }),
            ),
        ]);
        let mut report = json!({
            "command": "smooth",
            "input": f.asked.input.display().to_string(),
            "output": f.asked.output.display().to_string(),
            "parameters": Value::Object(parameters),
            "counts": {
                "points": s.points, "valid": s.valid, "smoothed": s.smoothed,
                "not_smoothed": s.valid - s.smoothed, "invalid": s.points - s.valid, "seeds": s.seeds,
            },
            "timings_ms": {
                "read": f.read_ms, "index": s.index_ms, "filter": s.filter_ms, "write": f.write_ms, "total": ms(f.started),
            },
            "metrics": {
                "fraction_smoothed": s.smoothed as f64 / s.valid.max(1) as f64,
                "mean_radius": f.mean_radius,
                "mean_entropy": f.mean_entropy,
                "neighbors_visited": s.neighbors_visited, "estimated_pairs": s.estimated_pairs,
                "mean_neighbors": mean_neighbours,
            },
        });
        if let Some(budget) = &f.budget {
            report["memory"] = budget.clone();
        }
        println!("{report}");
    } else {
        println!(
            "{}: {} {} r={}: smoothed {} of {} valid points ({} in all) in {:.1} ms (index {:.1} ms) -> {}",
            f.asked.input.display(),
            options.filter,
            options.method,
            options.radius,
            s.smoothed,
            s.valid,
            s.points,
            s.filter_ms,
            s.index_ms,
            f.asked.output.display()
        );
    }
}
