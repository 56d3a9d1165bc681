//! Threshold sweeps: the results of many thresholds from one query per
//! point, each equal to a separate run.

use super::*;

impl Smoother {
    /// Point i under each threshold (`plans[t]`: the batch walk of
    /// `thresholds[t]`): one evidence, a decision per threshold, the filter
    /// once per distinct step they ask for.
    pub(super) fn sweep_point(
        &self,
        i: usize,
        thresholds: &[f64],
        plans: &[BatchPlan],
        s: &mut Scratch,
    ) -> Vec<PointOutcome> {
        let input = self.index.colors()[i];
        if !is_valid_position(&self.index.positions()[i]) {
            return vec![PointOutcome::untouched(input); thresholds.len()];
        }
        let (evidence, queried) = self.evidence(i, s);
        s.applied.clear();
        (0..thresholds.len())
            .map(|t| {
                let decision = self.decide(i, &evidence, thresholds[t], plans.get(t));
                let (color, members) = match decision.step {
                    None => (input, 0),
                    Some(k) => match s.applied.iter().find(|a| a.0 == k) {
                        Some(&(_, color, members)) => (color, members),
                        None => {
                            let (color, members) = self.filter_at(i, k, queried > 0, s);
                            s.applied.push((k, color, members));
                            (color, members)
                        }
                    },
                };
                self.outcome(input, decision, queried, color, members)
            })
            .collect()
    }
}

/// The results of several thresholds at once — each equal to a separate run
/// with that threshold — for parameter sweeps: every point is queried once at
/// R, its entropy profile computed once, and the filter evaluated once per
/// distinct radius the thresholds ask of it. `stats.filter_ms` is the shared
/// time of the whole sweep.
pub fn sweep_thresholds(
    positions: &[[f32; 3]],
    colors: &[[u8; 3]],
    options: &SmoothOptions,
    thresholds: &[f64],
) -> Result<Vec<SmoothOutput>> {
    for &t in thresholds {
        options.clone().with_threshold(t).validate()?;
    }
    let started = web_time::Instant::now();
    // Batch walks once per threshold below.
    let smoother = Smoother::prepare(positions, colors, options.clone(), IndexKind::default())?;
    let plans: Vec<BatchPlan> = match options.method {
        Method::Batch => {
            let walk = BatchWalk::whole(smoother.len(), options.seed);
            (thresholds.iter())
                .map(|&t| smoother.walk_batch(t, &walk))
                .collect()
        }
        _ => Vec::new(),
    };
    let n = colors.len();
    let per_threshold: Vec<Vec<PointOutcome>> = match options.filter {
        Filter::Lattice => smoother.lattice_outcomes(0..n, thresholds, &plans),
        _ => {
            let per_point: Vec<Vec<PointOutcome>> =
                map_blocks(0..n, Scratch::default, |s, block| {
                    block
                        .map(|i| smoother.sweep_point(i, thresholds, &plans, s))
                        .collect()
                });
            (0..thresholds.len())
                .map(|t| per_point.iter().map(|p| p[t]).collect())
                .collect()
        }
    };
    let filter_ms = started.elapsed().as_secs_f64() * 1e3;
    let valid = positions.iter().filter(|p| is_valid_position(p)).count();
    Ok((0..thresholds.len())
        .map(|t| {
            let stats = SmoothStats {
                points: n,
                valid,
                seeds: plans.get(t).map(|p| p.seeds),
                index_ms: smoother.index_ms,
                estimated_pairs: smoother.estimated_pairs,
                filter_ms,
                ..SmoothStats::default()
            };
            assemble(per_threshold[t].iter(), stats)
        })
        .collect())
}
