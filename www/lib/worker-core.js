// The worker side of ColorSmoother: build the index once, smooth the given
// range in chunks (reporting progress after each), post the slice back with
// its buffers transferred.

const CHUNK = 8192;

export function serveSmoothing(msg, Smoother, post) {
  const { job, positions, colors, options, start, end } = msg;
  let smoother;
  try {
    smoother = new Smoother(positions, colors, options);
    const n = end - start;
    const out = {
      colors: new Uint8Array(3 * n),
      smoothed: new Uint8Array(n),
      radius: new Float32Array(n),
      entropy: new Float32Array(n),
    };
    const stats = { valid: 0, smoothed: 0, seeds: null, neighborsVisited: 0, indexMs: 0, filterMs: 0 };
    for (let s = start; s < end; s += CHUNK) {
      const e = Math.min(s + CHUNK, end);
      const r = smoother.run(s, e);
      out.colors.set(r.colors, 3 * (s - start));
      out.smoothed.set(r.smoothed, s - start);
      out.radius.set(r.radius, s - start);
      out.entropy.set(r.entropy, s - start);
      stats.valid += r.stats.valid;
      stats.smoothed += r.stats.smoothed;
      stats.seeds = r.stats.seeds;
      stats.neighborsVisited += r.stats.neighborsVisited;
      stats.indexMs = r.stats.indexMs;
      stats.filterMs += r.stats.filterMs;
      post({ type: 'progress', job, done: e - start });
    }
    post({ type: 'result', job, ...out, stats }, [out.colors.buffer, out.smoothed.buffer, out.radius.buffer, out.entropy.buffer]);
  } catch (error) {
    post({ type: 'error', job, message: error?.message ?? String(error) });
  } finally {
    smoother?.free();
  }
}
