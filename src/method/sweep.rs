//! Threshold sweeps: the results of many thresholds, and of several filters,
//! from one query per point, each equal to a separate run.

use super::*;

impl Smoother {
    /// Point i under each kernel and threshold (`plans[t]`: the batch walk
    /// of `thresholds[t]`), kernel-major: one evidence, a decision per
    /// threshold, each kernel once per distinct step they ask for.
    pub(super) fn sweep_point(
        &self,
        i: usize,
        kernels: &[Kernel],
        thresholds: &[f64],
        plans: &[BatchPlan],
        s: &mut Scratch,
    ) -> Vec<PointOutcome> {
        let input = self.index.colors()[i];
        if !is_valid_position(&self.index.positions()[i]) {
            return vec![PointOutcome::untouched(input); kernels.len() * thresholds.len()];
        }
        let (evidence, queried) = self.evidence(i, s);
        let decisions: Vec<Decision> = (0..thresholds.len())
            .map(|t| self.decide(i, &evidence, thresholds[t], plans.get(t)))
            .collect();
        let mut outcomes = Vec::with_capacity(kernels.len() * thresholds.len());
        for kernel in kernels {
            s.applied.clear();
            for &decision in &decisions {
                let (color, members) = match decision.step {
                    None => (input, 0),
                    Some(k) => match s.applied.iter().find(|a| a.0 == k) {
                        Some(&(_, color, members)) => (color, members),
                        None => {
                            let (color, members) = self.filter_at(kernel, i, k, queried > 0, s);
                            s.applied.push((k, color, members));
                            (color, members)
                        }
                    },
                };
                outcomes.push(self.outcome(input, decision, queried, color, members));
            }
        }
        outcomes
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
    let mut per_filter =
        sweep_filters(positions, colors, std::slice::from_ref(options), thresholds)?;
    Ok(per_filter.swap_remove(0))
}

/// [`sweep_thresholds`] for several filters at once (`[filter][threshold]`):
/// options that differ only in their filter and its parameters (σs, σc, the
/// bilateral's range) share every point's query, evidence and decisions, and
/// each filter is evaluated once per distinct radius; each result equals a
/// separate run. The lattice sweeps alone.
pub fn sweep_filters(
    positions: &[[f32; 3]],
    colors: &[[u8; 3]],
    filters: &[SmoothOptions],
    thresholds: &[f64],
) -> Result<Vec<Vec<SmoothOutput>>> {
    let Some(options) = filters.first() else {
        return Ok(Vec::new());
    };
    for o in filters {
        for &t in thresholds {
            o.clone().with_threshold(t).validate()?;
        }
        let shared = |o: &SmoothOptions| (o.method, o.radius.to_bits(), o.seed, o.max_pairs);
        if shared(o) != shared(options) || (filters.len() > 1 && o.filter == Filter::Lattice) {
            return Err(Error::invalid(
                "filters",
                format!("{} with {}, r = {}", o.filter, o.method, o.radius),
                "a sweep over filters needs one method, radius, seed and work budget, and no lattice",
            ));
        }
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
    let (runs, k) = (filters.len() * thresholds.len(), thresholds.len());
    let valid = positions.iter().filter(|p| is_valid_position(p)).count();
    let stats = |run: usize| SmoothStats {
        points: n,
        valid,
        seeds: plans.get(run % k).map(|p| p.seeds),
        index_ms: smoother.index_ms,
        estimated_pairs: smoother.estimated_pairs,
        ..SmoothStats::default()
    };
    let none = &|_: usize| {};
    let mut outputs: Vec<SmoothOutput> = match options.filter {
        Filter::Lattice => {
            let outcome = smoother.lattice_outcomes(0..n, thresholds, &plans);
            (0..runs)
                .map(|t| assemble(0..n, || (), |_, i| outcome(i, t), none, stats(t)))
                .collect()
        }
        _ => {
            let kernels: Vec<Kernel> = filters.iter().map(Kernel::new).collect();
            let per_point: Vec<Vec<PointOutcome>> =
                map_blocks(0..n, Scratch::default, |s, block| {
                    block
                        .map(|i| smoother.sweep_point(i, &kernels, thresholds, &plans, s))
                        .collect()
                });
            (0..runs)
                .map(|run| assemble(0..n, || (), |_, i| per_point[i][run], none, stats(run)))
                .collect()
        }
    };
    let filter_ms = started.elapsed().as_secs_f64() * 1e3;
    for out in &mut outputs {
        out.stats.filter_ms = filter_ms;
    }
    let mut runs = outputs.into_iter();
    Ok((0..filters.len())
        .map(|_| runs.by_ref().take(k).collect())
        .collect())
}
