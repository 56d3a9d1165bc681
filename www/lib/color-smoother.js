// ColorSmoother: splits a cloud over N workers, each holding the whole cloud
// and smoothing its share of index ranges; the slices are exactly the
// single-run result (SPEC's methods only read input colors, and the batch
// method's visiting walk is repeated, serially, by every worker before it
// smooths its own slices). The ranges are dealt out in turn, several per
// worker, so that parts of the scan that cost more (near surfaces have
// larger neighbourhoods) are shared too. The lattice over every point (its
// original method) is global instead: each worker gets a spatial slab of
// the cloud with a halo as wide as the lattice reaches (latticeSlabs, from
// the core, whose halo is the tiles' rule) and smooths its own points of it, bit for bit the one-lattice
// result, holding only its slab. Environment-agnostic: the browser and Node
// entries pass in how to spawn a worker.

const MIN_POINTS_PER_WORKER = 4096;
/** Ranges per worker: balance against the per-range overhead. */
const RANGES_PER_WORKER = 8;

/** [start, end) ranges of 0..n dealt out in turn to `count` workers. */
export function dealRanges(n, count) {
  const pieces = Math.max(count, Math.min(count * RANGES_PER_WORKER, Math.floor(n / 2048)));
  const shares = Array.from({ length: count }, () => []);
  for (let j = 0; j < pieces; j++) {
    const start = Math.floor((n * j) / pieces);
    const end = Math.floor((n * (j + 1)) / pieces);
    if (end > start) shares[j % count].push([start, end]);
  }
  return shares;
}

/**
 * The pieces of a slab's member runs (`runs`: j, i, len triples for
 * members[j + k] = i + k, ascending) within `ranges` of its members
 * (ascending [start, end) pairs), as `[j, i, len]`: a slab along an axis of a
 * scan is a few hundred runs, each copied whole.
 */
export function* piecesOf(runs, ranges) {
  let r = 0;
  for (const [start, end] of ranges.filter(([start, end]) => end > start)) {
    while (r < runs.length && runs[r] + runs[r + 2] <= start) r += 3;
    for (let q = r; q < runs.length && runs[q] < end; q += 3) {
      const from = Math.max(start, runs[q]);
      yield [from, runs[q + 1] + from - runs[q], Math.min(end, runs[q] + runs[q + 2]) - from];
    }
  }
}

function abortError() {
  return new DOMException('colorsmooth: smoothing was cancelled', 'AbortError');
}

export class ColorSmootherCore {
  /**
   * @param {{workers: number, spawn: () => WorkerPort, ColorInput: Function, latticeSlabs: Function, addStats: Function}} config —
   *   a WorkerPort has post(message, transfer), listen(onMessage, onError) and
   *   terminate(); ColorInput is the wasm class that turns a client's colors
   *   into sRGB levels and the results back (SPEC §9); latticeSlabs the wasm
   *   function that cuts a lattice run into slabs; addStats the core's sum of
   *   the workers' statistics.
   */
  constructor({ workers, spawn, ColorInput, latticeSlabs, addStats }) {
    if (!Number.isInteger(workers) || workers < 1) throw new Error(`workers must be a positive integer, got ${workers}`);
    this.workers = workers;
    this._spawn = spawn;
    this._ColorInput = ColorInput;
    this._latticeSlabs = latticeSlabs;
    this._addStats = addStats;
    this._pool = [];
    this._queue = Promise.resolve();
    this._job = 0;
  }

  /**
   * Smooths `colors` (a typed array or a three.js color attribute) of the
   * cloud `positions` (Float32Array, xyz…). Resolves `{ colors, smoothed,
   * radius, entropy, stats }`, the colors in the input's representation.
   */
  smooth(positions, colors, options = {}, { onProgress, signal, ...control } = {}) {
    const run = () => this._run(positions, colors, options, { onProgress, signal, control });
    const result = this._queue.then(run, run);
    this._queue = result.catch(() => {});
    return result;
  }

  /** Stops every worker; the next smooth() starts new ones. */
  terminate() {
    for (const w of this._pool) w.terminate();
    this._pool = [];
  }

  _worker(k) {
    while (this._pool.length <= k) this._pool.push(this._spawn());
    return this._pool[k];
  }

  _run(positions, colors, options, { onProgress, signal, control }) {
    return new Promise((resolve, reject) => {
      if (signal?.aborted) return reject(abortError());
      if (!(positions instanceof Float32Array)) {
        throw new Error(`positions must be a Float32Array (x, y, z per point), got ${positions?.constructor?.name ?? typeof positions}`);
      }
      if (positions.length % 3 !== 0) throw new Error(`positions has ${positions.length} values, not a multiple of 3`);
      if (options === null || typeof options !== 'object') throw new Error(`options must be a plain object, got ${options === null ? 'null' : typeof options}`);
      const n = positions.length / 3;
      // The run's time counts from here: the colors' levels and the slabs are its work too.
      const started = performance.now();
      const input = new this._ColorInput(colors, control);
      const rgb = input.levels;
      if (rgb.length !== 3 * n) {
        input.free();
        throw new Error(`length mismatch: ${n} positions but ${rgb.length / 3} colors`);
      }

      const job = ++this._job;
      const parts = this._parts(positions, rgb, options, Math.max(1, Math.min(this.workers, Math.ceil(n / MIN_POINTS_PER_WORKER))));
      const count = parts.length;
      const out = {
        colors: new Uint8Array(3 * n),
        smoothed: new Uint8Array(n),
        radius: new Float32Array(n),
        entropy: new Float32Array(n),
      };
      const done = new Array(count).fill(0);
      const stats = [];
      let pending = count;
      let settled = false;
      const finish = (error) => {
        if (settled) return;
        settled = true;
        signal?.removeEventListener('abort', onAbort);
        if (error) {
          input.free();
          // A worker that failed or was cancelled mid-job is not reused.
          this.terminate();
          reject(error);
          return;
        }
        let colorsOut;
        let summed;
        try {
          colorsOut = input.finish(out.colors, out.smoothed);
          summed = stats.reduce((total, part) => this._addStats(total, part, 'workers'));
        } catch (e) {
          reject(e);
          return;
        } finally {
          input.free();
        }
        resolve({
          colors: colorsOut,
          smoothed: out.smoothed,
          radius: out.radius,
          entropy: out.entropy,
          stats: {
            ...summed,
            elapsedMs: performance.now() - started,
            workers: count,
            workerMemoryBytes: Math.max(...stats.map((s) => s.memoryBytes)),
          },
        });
      };
      const onAbort = () => finish(abortError());
      signal?.addEventListener('abort', onAbort);

      for (let k = 0; k < count; k++) {
        const { ranges, runs } = parts[k];
        const worker = this._worker(k);
        worker.listen(
          (msg) => {
            if (msg.job !== job || settled) return;
            if (msg.type === 'progress') {
              done[k] = msg.done;
              const total = done.reduce((a, b) => a + b, 0);
              onProgress?.({ done: total, total: n, fraction: n ? total / n : 1, elapsedMs: performance.now() - started });
            } else if (msg.type === 'error') {
              finish(new Error(msg.message));
            } else if (msg.type === 'result') {
              // The worker's slices, concatenated in the order of its ranges
              // (of its slab's members, when it has a slab).
              let at = 0;
              for (const [j, i, len] of runs ? piecesOf(runs, ranges) : ranges.map(([start, end]) => [start, start, end - start])) {
                out.colors.set(msg.colors.subarray(3 * at, 3 * (at + len)), 3 * i);
                out.smoothed.set(msg.smoothed.subarray(at, at + len), i);
                out.radius.set(msg.radius.subarray(at, at + len), i);
                out.entropy.set(msg.entropy.subarray(at, at + len), i);
                at += len;
              }
              stats.push(msg.stats);
              if (--pending === 0) finish();
            }
          },
          (error) => finish(error instanceof Error ? error : new Error(String(error?.message ?? error))),
        );
        const { positions: p, colors: c } = parts[k];
        worker.post({ type: 'smooth', job, positions: p, colors: c, options: { ...options }, ranges }, [p.buffer, c.buffer]);
      }
    });
  }

  /**
   * What each of up to `count` workers gets: its cloud (copies, to be
   * transferred), the ranges of it to smooth, and for a slab the runs of the
   * cloud's points behind its points (`runs`, see piecesOf; none when it
   * holds the whole cloud).
   */
  _parts(positions, rgb, options, count) {
    const slabs = count > 1 ? this._latticeSlabs?.(positions, options, count) : null;
    if (!slabs || slabs.length < 2) {
      // Every worker needs the whole cloud: each gets its own copy.
      return dealRanges(positions.length / 3, count).map((ranges) => ({ positions: positions.slice(), colors: rgb.slice(), ranges, runs: null }));
    }
    return slabs.map(({ members, owned, runs }) => {
      const p = new Float32Array(3 * members.length);
      const c = new Uint8Array(3 * members.length);
      for (let r = 0; r < runs.length; r += 3) {
        const [j, i, len] = [runs[r], runs[r + 1], runs[r + 2]];
        p.set(positions.subarray(3 * i, 3 * (i + len)), 3 * j);
        c.set(rgb.subarray(3 * i, 3 * (i + len)), 3 * j);
      }
      const ranges = [];
      for (let r = 0; r < owned.length; r += 2) ranges.push([owned[r], owned[r + 1]]);
      return { positions: p, colors: c, ranges, runs };
    });
  }
}
