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
    parts.into_iter().flatten().collect()
}

/// Fills `out[i] = f(i)` in fixed blocks: on rayon's pool natively, in
/// order on wasm; each item depends only on its index.
pub fn fill_blocks<T, F>(out: &mut [T], f: F)
where
    T: Send,
    F: Fn(usize) -> T + Sync + Send,
{
    #[cfg(not(target_arch = "wasm32"))]
    {
        use rayon::prelude::*;
        out.par_chunks_mut(BLOCK)
            .enumerate()
            .for_each(|(b, chunk)| {
                for (k, o) in chunk.iter_mut().enumerate() {
                    *o = f(b * BLOCK + k);
                }
            });
    }
    #[cfg(target_arch = "wasm32")]
    for (i, o) in out.iter_mut().enumerate() {
        *o = f(i);
    }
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
