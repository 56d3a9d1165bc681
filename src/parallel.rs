//! Work split into fixed blocks of points: on rayon's pool natively, in order
//! on wasm. Blocks are fixed by the point count alone, so the result never
//! depends on the number of threads.

use std::ops::Range;

/// Points per block: large enough to amortise scheduling, small enough for
/// smooth progress reports.
pub const BLOCK: usize = 2048;

/// Maps `f` over consecutive blocks of `range` and concatenates the results
/// in block order; `init` makes one scratch per worker.
pub fn map_blocks<T, S, I, F>(range: Range<usize>, init: I, f: F) -> Vec<T>
where
    T: Send,
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, Range<usize>) -> Vec<T> + Sync + Send,
{
    map_blocks_of(BLOCK, range, init, f)
}

/// [`map_blocks`] with blocks of `size` items.
pub fn map_blocks_of<T, S, I, F>(size: usize, range: Range<usize>, init: I, f: F) -> Vec<T>
where
    T: Send,
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, Range<usize>) -> Vec<T> + Sync + Send,
{
    let size = size.max(1);
    let start = range.start;
    let end = range.end.max(start);
    let blocks = (end - start).div_ceil(size);
    let block_range = move |b: usize| start + b * size..(start + (b + 1) * size).min(end);
    #[cfg(not(target_arch = "wasm32"))]
    let parts: Vec<Vec<T>> = {
        use rayon::prelude::*;
        (0..blocks)
            .into_par_iter()
            .map_init(&init, |s, b| f(s, block_range(b)))
            .collect()
    };
    #[cfg(target_arch = "wasm32")]
    let parts: Vec<Vec<T>> = {
        let mut s = init();
        (0..blocks).map(|b| f(&mut s, block_range(b))).collect()
    };
    let mut all = Vec::with_capacity(parts.iter().map(Vec::len).sum());
    for part in parts {
        all.extend(part);
    }
    all
}

/// Fills `out` in fixed blocks of `size` items: `f(first, block)` writes the
/// items from index `first` on (for work that walks forward through a
/// block, or makes several items at once), on rayon's pool natively, in
/// order on wasm.
pub fn fill_runs<T, F>(size: usize, out: &mut [T], f: F)
where
    T: Send,
    F: Fn(usize, &mut [T]) + Sync + Send,
{
    let size = size.max(1);
    #[cfg(not(target_arch = "wasm32"))]
    {
        use rayon::prelude::*;
        out.par_chunks_mut(size)
            .enumerate()
            .for_each(|(b, chunk)| f(b * size, chunk));
    }
    #[cfg(target_arch = "wasm32")]
    for (b, chunk) in out.chunks_mut(size).enumerate() {
        f(b * size, chunk);
    }
}

/// A copy of `items`, made in blocks side by side natively (the first
/// touch of a large copy's pages is most of its cost, and the threads share
/// it), in order on wasm.
pub fn copied<T: Copy + Default + Send + Sync>(items: &[T]) -> Vec<T> {
    let mut out = vec![T::default(); items.len()];
    fill_runs(1 << 16, &mut out, |first, part| {
        part.copy_from_slice(&items[first..first + part.len()])
    });
    out
}

/// [`fill_runs`] over two outputs at once: block b holds `size` items of
/// `a` and `size · per` items of `b`, from item b · `size` of `a` on.
pub fn fill_runs_zip<A, B, F>(size: usize, per: usize, a: &mut [A], b: &mut [B], f: F)
where
    A: Send,
    B: Send,
    F: Fn(usize, &mut [A], &mut [B]) + Sync + Send,
{
    let size = size.max(1);
    #[cfg(not(target_arch = "wasm32"))]
    {
        use rayon::prelude::*;
        a.par_chunks_mut(size)
            .zip(b.par_chunks_mut(size * per.max(1)))
            .enumerate()
            .for_each(|(k, (x, y))| f(k * size, x, y));
    }
    #[cfg(target_arch = "wasm32")]
    for (k, (x, y)) in a
        .chunks_mut(size)
        .zip(b.chunks_mut(size * per.max(1)))
        .enumerate()
    {
        f(k * size, x, y);
    }
}

/// Maps `f` over `parts` (disjoint pieces of one job's outputs, such as the
/// same block of several arrays) and returns the results in part order;
/// `init` makes one scratch per worker. On rayon's pool natively, in order
/// on wasm.
pub fn map_parts<P, T, S, I, F>(parts: Vec<P>, init: I, f: F) -> Vec<T>
where
    P: Send,
    T: Send,
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, P) -> T + Sync + Send,
{
    #[cfg(not(target_arch = "wasm32"))]
    {
        use rayon::prelude::*;
        parts.into_par_iter().map_init(&init, &f).collect()
    }
    #[cfg(target_arch = "wasm32")]
    {
        let mut s = init();
        parts.into_iter().map(|p| f(&mut s, p)).collect()
    }
}

/// Runs `f` on each item (independent parts of one job): on rayon's pool
/// natively, in order on wasm.
pub fn each<T: Send, F: Fn(T) + Sync + Send>(items: Vec<T>, f: F) {
    #[cfg(not(target_arch = "wasm32"))]
    {
        use rayon::prelude::*;
        items.into_par_iter().for_each(f);
    }
    #[cfg(target_arch = "wasm32")]
    items.into_iter().for_each(f);
}

/// Sorts in place: rayon's parallel sort natively, the standard one on wasm.
pub fn sort_unstable<T: Ord + Send>(items: &mut [T]) {
    #[cfg(not(target_arch = "wasm32"))]
    {
        use rayon::prelude::*;
        items.par_sort_unstable();
    }
    #[cfg(target_arch = "wasm32")]
    items.sort_unstable();
}

/// Threads the current pool runs on (1 on wasm).
pub fn threads() -> usize {
    #[cfg(not(target_arch = "wasm32"))]
    return rayon::current_num_threads();
    #[cfg(target_arch = "wasm32")]
    1
}

/// Runs `f` on a pool of `threads` threads (natively; on wasm, where the
/// core runs in order, `f` just runs). `None` runs on the caller's pool (all
/// cores unless set); 0 threads, or a pool the system refuses, is an error.
/// Results never depend on the thread count (blocks are fixed by the points).
pub fn with_threads<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> crate::Result<T> + Send,
) -> crate::Result<T> {
    use crate::error::Error;
    match threads {
        None => f(),
        Some(0) => Err(Error::invalid("threads", 0, "must be at least 1")),
        #[cfg(not(target_arch = "wasm32"))]
        Some(k) => rayon::ThreadPoolBuilder::new()
            .num_threads(k)
            .build()
            .map_err(|_| {
                Error::invalid(
                    "threads",
                    k,
                    "the system refused a thread pool of that size",
                )
            })?
            .install(f),
        #[cfg(target_arch = "wasm32")]
        Some(_) => f(),
    }
}
