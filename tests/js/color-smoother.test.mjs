// ColorSmoother over worker threads: identical results for any worker count,
// progress, cancellation, three.js-style Float32 colors, errors.
import assert from 'node:assert/strict';
import { createRequire } from 'node:module';
import { test } from 'node:test';
import { ColorSmoother, latticeSlabs, makeScene, smooth } from '../../www/lib/node.mjs';
import { chunksOf } from '../../www/lib/worker-core.js';
import { piecesOf } from '../../www/lib/color-smoother.js';

const frame = makeScene('office', 320, 240, 0, { noise: { kind: 'gaussian', sigma: 10, seed: 4 } });

test('1 and 2 workers give the single-call result for every method', async () => {
  const one = new ColorSmoother({ workers: 1 });
  const two = new ColorSmoother({ workers: 2 });
  try {
    for (const method of ['original', 'discrimination', 'variation', 'batch']) {
      const options = { filter: 'bilateral', method, radius: 0.04, threshold: 4.5 };
      const direct = smooth(frame.positions, frame.colors, options);
      const a = await one.smooth(frame.positions, frame.colors, options);
      const b = await two.smooth(frame.positions, frame.colors, options);
      assert.equal(a.stats.workers, 1);
      assert.equal(b.stats.workers, 2);
      for (const key of ['colors', 'smoothed', 'radius', 'entropy']) {
        assert.deepEqual(a[key], direct[key], `${method} ${key}, 1 worker`);
        assert.deepEqual(b[key], direct[key], `${method} ${key}, 2 workers`);
      }
      assert.equal(b.stats.smoothed, direct.stats.smoothed, method);
      assert.equal(b.stats.neighborsVisited, direct.stats.neighborsVisited, method);
    }
  } finally {
    one.terminate();
    two.terminate();
  }
});

test('the lattice over 2 and 3 workers, a spatial slab each, gives the one-lattice result; each worker holds less', async () => {
  for (const options of [{ filter: 'lattice', radius: 0.03, sigmaC: 10 }, { filter: 'lattice', radius: 0.05, range: 'none' }]) {
    const direct = smooth(frame.positions, frame.colors, options);
    const slabs = latticeSlabs(frame.positions, options, 3);
    assert.equal(slabs.length, 3);
    const owned = slabs.flatMap(({ members, owned: o }) => Array.from({ length: o.length / 2 }, (_, r) => Array.from(members.subarray(o[2 * r], o[2 * r + 1])))).flat();
    assert.deepEqual(owned.sort((a, b) => a - b), Array.from({ length: frame.positions.length / 3 }, (_, i) => i), 'every point owned once');
    for (const { members, runs } of slabs) {
      const expanded = [];
      for (let r = 0; r < runs.length; r += 3) for (let k = 0; k < runs[r + 2]; k++) expanded[runs[r] + k] = runs[r + 1] + k;
      assert.deepEqual(expanded, Array.from(members), 'the runs are the members');
    }
    let oneWorker;
    for (const workers of [1, 2, 3]) {
      const pool = new ColorSmoother({ workers });
      try {
        const out = await pool.smooth(frame.positions, frame.colors, options);
        assert.equal(out.stats.workers, workers);
        assert.equal(out.stats.valid, direct.stats.valid, `${workers} workers count each point once`);
        for (const key of ['colors', 'smoothed', 'radius']) assert.deepEqual(out[key], direct[key], `${options.range ?? 'rgb'} ${key}, ${workers} workers`);
        if (workers === 1) oneWorker = out.stats.workerMemoryBytes;
        else assert.ok(out.stats.workerMemoryBytes < oneWorker, `${workers} workers: ${out.stats.workerMemoryBytes} B each, one worker ${oneWorker} B`);
      } finally {
        pool.terminate();
      }
    }
  }
  // Only the lattice's original method splits: the others come back null.
  assert.equal(latticeSlabs(frame.positions, { filter: 'lattice', method: 'variation' }, 2), null);
  assert.equal(latticeSlabs(frame.positions, { filter: 'bilateral' }, 2), null);
});

test('the ranges dealt to workers cover every point once, in turn', async () => {
  const { dealRanges } = await import('../../www/lib/color-smoother.js');
  for (const [n, count] of [[0, 1], [5000, 1], [76800, 2], [307200, 3], [4097, 2]]) {
    const shares = dealRanges(n, count);
    assert.equal(shares.length, count);
    const all = shares.flat().sort((a, b) => a[0] - b[0]);
    let next = 0;
    for (const [start, end] of all) {
      assert.equal(start, next, `n ${n}, ${count} workers`);
      assert.ok(end > start);
      next = end;
    }
    assert.equal(next, n);
    // Consecutive ranges go to different workers.
    if (count > 1 && all.length >= count) assert.notDeepEqual(shares[0][0], shares[1][0]);
  }
});

test('progress rises to the total', async () => {
  const cs = new ColorSmoother({ workers: 2 });
  const events = [];
  await cs.smooth(frame.positions, frame.colors, { filter: 'mean' }, { onProgress: (p) => events.push(p) });
  cs.terminate();
  assert.ok(events.length >= 4, `${events.length} events`);
  for (let k = 1; k < events.length; k++) assert.ok(events[k].done >= events[k - 1].done);
  const last = events.at(-1);
  assert.equal(last.total, frame.positions.length / 3);
  assert.equal(last.done, last.total);
  assert.equal(last.fraction, 1);
});

test('an AbortSignal cancels a long run, and the next run works', async () => {
  const cs = new ColorSmoother({ workers: 2 });
  const big = makeScene('room', 640, 480, 0, { noise: { kind: 'gaussian', sigma: 10 } });
  const controller = new AbortController();
  let progressed = 0;
  const long = cs.smooth(big.positions, big.colors, { filter: 'median', method: 'variation', radius: 0.11 }, {
    signal: controller.signal,
    onProgress: () => progressed++,
  });
  setTimeout(() => controller.abort(), 200);
  const started = performance.now();
  await assert.rejects(long, (e) => e.name === 'AbortError');
  assert.ok(performance.now() - started < 2000, 'cancellation is prompt');
  const again = await cs.smooth(frame.positions, frame.colors, { filter: 'mean' });
  assert.deepEqual(again.colors, smooth(frame.positions, frame.colors, { filter: 'mean' }).colors);
  await assert.rejects(cs.smooth(frame.positions, frame.colors, {}, { signal: AbortSignal.abort() }), { name: 'AbortError' });
  cs.terminate();
});

test('three.js-style Float32 colors in and out', async () => {
  const cs = new ColorSmoother({ workers: 2 });
  const float = Float32Array.from(frame.colors, (v) => v / 255);
  const r = await cs.smooth(frame.positions, float, { filter: 'gaussian' }, { outputFloat: true });
  cs.terminate();
  const direct = smooth(frame.positions, frame.colors, { filter: 'gaussian' });
  assert.ok(r.colors instanceof Float32Array);
  assert.deepEqual(Uint8Array.from(r.colors, (v) => Math.round(v * 255)), direct.colors);
});

test('bad options reject with messages naming the problem', async () => {
  const cs = new ColorSmoother({ workers: 2 });
  await assert.rejects(cs.smooth(frame.positions, frame.colors, { radius: 0 }), /radius = 0/);
  await assert.rejects(cs.smooth(frame.positions, frame.colors, { metod: 'batch' }), /unknown option key "metod"/);
  await assert.rejects(cs.smooth(frame.positions, frame.colors, { method: 'fast' }), /unknown method "fast"/);
  await assert.rejects(cs.smooth(frame.positions, frame.colors.subarray(6)), /length mismatch/);
  await assert.rejects(cs.smooth([0, 0, 0], new Uint8Array(3)), /positions must be a Float32Array/);
  await assert.rejects(cs.smooth(frame.positions, 'red'), /colors must be a Uint8Array/);
  // Still usable afterwards.
  const ok = await cs.smooth(frame.positions, frame.colors, { filter: 'mean' });
  assert.equal(ok.stats.points, frame.positions.length / 3);
  cs.terminate();
  assert.throws(() => new ColorSmoother({ workers: 0 }), /workers must be a positive integer/);
});

test('the CommonJS ColorSmoother works too', async () => {
  const cjs = createRequire(import.meta.url)('../../www/lib/node.cjs');
  const cs = new cjs.ColorSmoother({ workers: 2 });
  const r = await cs.smooth(frame.positions, frame.colors, { filter: 'median', method: 'batch', radius: 0.05 });
  await cs.terminate();
  assert.deepEqual(r.colors, smooth(frame.positions, frame.colors, { filter: 'median', method: 'batch', radius: 0.05 }).colors);
});

test('a run above the work budget is refused up front, and maxPairs raises it', async () => {
  const pool = new ColorSmoother({ workers: 2 });
  try {
    const huge = { filter: 'mean', radius: 3 };
    assert.throws(() => smooth(frame.positions, frame.colors, huge), /neighbour pairs \(radius 3 m over \d+ valid points\), above the work budget maxPairs = 4\.00e9: use a smaller radius, or raise maxPairs/);
    await assert.rejects(pool.smooth(frame.positions, frame.colors, huge), /above the work budget/);
    // The pool still works after the refusal; a small budget refuses a small run.
    const ok = await pool.smooth(frame.positions, frame.colors, { filter: 'mean', radius: 0.02 });
    assert.ok(ok.stats.estimatedPairs > ok.stats.neighborsVisited);
    assert.throws(() => smooth(frame.positions, frame.colors, { radius: 0.02, maxPairs: 1000 }), /maxPairs = 1\.00e3/);
    assert.throws(() => smooth(frame.positions, frame.colors, { maxPairs: -1 }), /option maxPairs must be a non-negative integer/);
  } finally {
    pool.terminate();
  }
});

test('a worker that crashes rejects the run; the next run starts new workers; overlapping runs are queued', async () => {
  const { Worker } = await import('node:worker_threads');
  const { ColorSmootherCore } = await import('../../www/lib/color-smoother.js');
  const { ColorInput, addStats } = await import('../../www/lib/node.mjs');
  const port = (worker) => ({
    post: (message, transfer) => worker.postMessage(message, transfer),
    listen(onMessage, onError) {
      worker.removeAllListeners('message').removeAllListeners('error');
      worker.on('message', onMessage).on('error', onError);
    },
    terminate: () => worker.terminate(),
  });
  let spawned = 0;
  const pool = new ColorSmootherCore({
    workers: 2,
    ColorInput,
    addStats,
    spawn: () => {
      spawned += 1;
      // The first worker dies on its first message, as an out-of-memory worker would.
      if (spawned === 1) return port(new Worker("require('node:worker_threads').parentPort.on('message', () => { throw new Error('worker died'); });", { eval: true }));
      return port(new Worker(new URL('../../www/lib/node-worker.mjs', import.meta.url)));
    },
  });
  const options = { filter: 'gaussian', radius: 0.03 };
  await assert.rejects(pool.smooth(frame.positions, frame.colors, options), /worker died/);
  const want = smooth(frame.positions, frame.colors, options).colors;
  // Two runs at once: queued, each the single-call result.
  const [a, b] = await Promise.all([
    pool.smooth(frame.positions, frame.colors, options),
    pool.smooth(frame.positions, frame.colors, { ...options, radius: 0.02 }),
  ]);
  assert.deepEqual(a.colors, want);
  assert.deepEqual(b.colors, smooth(frame.positions, frame.colors, { ...options, radius: 0.02 }).colors);
  assert.equal(spawned, 4, 'the failed pool was replaced by two new workers');
  pool.terminate();
});

test('a worker smooths its ranges in chunks of at most 8192 points, in order, many short ranges to a chunk', () => {
  const ranges = [[0, 5], [7, 7], [10, 8200], [9000, 30000], [30001, 30002]];
  const chunks = chunksOf(ranges);
  const size = (c) => c.reduce((a, x, k) => a + (k % 2 ? x - c[k - 1] : 0), 0);
  assert.deepEqual(chunks.map(size), [8192, 8192, 8192, 4620]);
  assert.deepEqual(chunks[0], [0, 5, 10, 8197]);
  assert.deepEqual(chunks[1], [8197, 8200, 9000, 17189]);
  // Together the chunks are the ranges, cut where a chunk fills.
  const points = (pairs) => pairs.flatMap((_, k) => (k % 2 ? Array.from({ length: pairs[k] - pairs[k - 1] }, (_, j) => pairs[k - 1] + j) : []));
  assert.deepEqual(points(chunks.flat()), points(ranges.flat()));
});

test("a slab's runs clipped to its owned ranges give each owned member's point, in order", () => {
  // members 3 4 5 | 9 10 | 12 13 14 15, as (j, i, len) runs.
  const runs = Uint32Array.from([0, 3, 3, 3, 9, 2, 5, 12, 4]);
  const members = [3, 4, 5, 9, 10, 12, 13, 14, 15];
  const ranges = [[1, 4], [4, 4], [5, 6], [7, 9]];
  const pieces = [...piecesOf(runs, ranges)];
  assert.deepEqual(pieces, [[1, 4, 2], [3, 9, 1], [5, 12, 1], [7, 14, 2]]);
  const points = pieces.flatMap(([j, i, len]) => Array.from({ length: len }, (_, k) => [members[j + k], i + k]));
  assert.deepEqual(points.map(([m]) => m), points.map(([, i]) => i), 'each piece maps members to their points');
  assert.deepEqual(points.map(([m]) => m), [4, 5, 9, 12, 14, 15]);
  assert.deepEqual([...piecesOf(runs, [[0, 9]])], [[0, 3, 3], [3, 9, 2], [5, 12, 4]]);
});
