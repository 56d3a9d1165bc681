// The worker side of ColorSmoother: build the index once, smooth the given
// ranges in chunks of about CHUNK points (reporting progress after each),
// post the slices back, concatenated in range order, with their buffers
// transferred, and the size of the worker's wasm memory (what holding the
// cloud costs it). A chunk may hold many short ranges — a lattice slab owns
// hundreds, one per scan line — in one call.

const CHUNK = 8192;

/** `ranges` in chunks of at most CHUNK points, each a flat start, end, … list. */
export function chunksOf(ranges) {
  const chunks = [];
  let chunk = [];
  let size = 0;
  for (const [start, end] of ranges) {
    for (let s = start; s < end; ) {
      const e = Math.min(end, s + CHUNK - size);
      chunk.push(s, e);
      size += e - s;
      s = e;
      if (size === CHUNK) {
        chunks.push(chunk);
        [chunk, size] = [[], 0];
      }
    }
  }
  if (size > 0) chunks.push(chunk);
  return chunks;
}

export function serveSmoothing(msg, { Smoother, addStats, memoryBytes }, post) {
  const { job, positions, colors, options, ranges } = msg;
  let smoother;
  try {
    smoother = new Smoother(positions, colors, options);
    const n = ranges.reduce((a, [start, end]) => a + end - start, 0);
    const out = {
      colors: new Uint8Array(3 * n),
      smoothed: new Uint8Array(n),
      radius: new Float32Array(n),
      entropy: new Float32Array(n),
    };
    // An empty run carries the run's own counts (seeds, index time, estimate).
    let stats = smoother.runRanges(new Uint32Array(0)).stats;
    let at = 0;
    for (const chunk of chunksOf(ranges)) {
      const r = smoother.runRanges(Uint32Array.from(chunk));
      out.colors.set(r.colors, 3 * at);
      out.smoothed.set(r.smoothed, at);
      out.radius.set(r.radius, at);
      out.entropy.set(r.entropy, at);
      at += r.smoothed.length;
      stats = addStats(stats, r.stats, 'ranges');
      post({ type: 'progress', job, done: at });
    }
    stats.memoryBytes = memoryBytes();
    post({ type: 'result', job, ...out, stats }, [out.colors.buffer, out.smoothed.buffer, out.radius.buffer, out.entropy.buffer]);
  } catch (error) {
    post({ type: 'error', job, message: error?.message ?? String(error) });
  } finally {
    smoother?.free();
  }
}
