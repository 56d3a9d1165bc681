// The browser module worker of a run within a memory budget: a Blob read
// by slices (FileReaderSync), the scratch space in one private file system
// file (block-scratch.js), the output written to another, all through the
// wasm binding's BudgetRun — the core code `colorsmooth smooth --memory`
// runs, so the same bytes. Its tiles are smoothed by a pool of tile workers
// (tile-worker.js), several at once: each bucket's bytes move to a free
// worker and its colors come back; they are taken in, in order, as they
// arrive. A LAZ is first decoded over the same workers, a range of chunks
// each (as the CLI decodes a chunk per thread), into files of the run's
// folder that the scan and the later passes read. The page holds the
// run's Web Lock (budget.js); stopping this worker stops its tile workers.
import init, { BudgetRun, decodeRanges } from '../pkg/colorsmooth.js';
import { blockScratch } from './block-scratch.js';
import { accessHandle, blobInput, concatenated } from './worker-handles.js';

/**
 * Decodes `blob`'s records over the worker `pool`, range k of `ranges`
 * (`[firstPoint, points]`) by worker k into file `decoded-k` of run
 * `folder`, telling `progress` the points decoded and `counts` the bytes
 * read; resolves to the files' names, in order.
 */
function decodeApart(pool, blob, ranges, folder, counts, progress) {
  const names = ranges.map((_, k) => `decoded-${k}`);
  const total = ranges.reduce((n, [, points]) => n + points, 0);
  const [done, read] = [ranges.map(() => 0), ranges.map(() => 0)];
  const sum = (values) => values.reduce((a, b) => a + b, 0);
  return new Promise((resolve, reject) => {
    let finished = 0;
    ranges.forEach(([first, points], k) => {
      const worker = pool[k];
      worker.onerror = (e) => reject(new Error(`colorsmooth: a decoding worker failed: ${e.message ?? 'it did not load'}`));
      worker.onmessage = ({ data }) => {
        if (data.error) return reject(new Error(data.error));
        [done[k], read[k]] = [data.type === 'decoded' ? points : data.done, data.bytesRead];
        counts.bytesRead = sum(read);
        progress('decoding', sum(done), total);
        if (data.type === 'decoded' && ++finished === ranges.length) resolve(names);
      };
      worker.postMessage({ decoding: { blob, first, points, folder, name: names[k] } });
    });
  });
}

/**
 * Buckets a group over the worker `pool`, job k (of `run.bucketingJobs`,
 * a range of records) by worker k, keeping the writes they post in
 * `scratch`; resolves to the group's buckets (`run.addBucketed`).
 */
function bucketApart(run, group, jobs, pool, blob, scratch, counts, progress) {
  const files = new Map();
  const [done, read] = [jobs.map(() => 0), jobs.map(() => 0)];
  const sum = (values) => values.reduce((a, b) => a + b, 0);
  const total = sum(jobs.map((job) => job.count));
  const parts = jobs.map(() => null);
  return new Promise((resolve, reject) => {
    jobs.forEach((job, k) => {
      const worker = pool[k];
      worker.onerror = (e) => reject(new Error(`colorsmooth: a bucketing worker failed: ${e.message ?? 'it did not load'}`));
      worker.onmessage = ({ data }) => {
        try {
          if (data.error) throw new Error(data.error);
          if (data.type === 'create') return files.set(data.name, scratch.create(data.name));
          if (data.type === 'write') return files.get(data.name).write(data.offset, data.bytes);
          if (data.type === 'remove') return scratch.remove(data.name);
          [done[k], read[k]] = [data.type === 'bucketed' ? job.count : data.done, data.bytesRead ?? read[k]];
          progress('bucketing', sum(done), total);
          if (data.type !== 'bucketed') return;
          parts[k] = data.counts;
          if (parts.every(Boolean)) resolve(run.addBucketed(group, parts));
        } catch (error) {
          reject(error);
        }
      };
      worker.postMessage({ bucketing: { blob, job } });
    });
  });
}

/** Bucket `bucket`'s bytes, its files removed: its parts' bytes, in order. */
function takeBucket(scratch, bucket) {
  const parts = bucket.parts.map((name) => scratch.take(name));
  if (parts.length === 1) return parts[0];
  const bytes = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const part of parts) {
    bytes.set(part, at);
    at += part.length;
  }
  return bytes;
}

/**
 * Smooths `buckets` over the worker `pool`, a bucket per free worker, and
 * gives each tile's colors to `run` in the buckets' order.
 */
function smoothGroup(run, buckets, scratch, pool, options, points, counts) {
  return new Promise((resolve, reject) => {
    const arrived = new Map();
    let [sent, added] = [0, 0];
    const send = (worker) => {
      if (sent === buckets.length) return;
      const k = sent++;
      const bytes = takeBucket(scratch, buckets[k]);
      worker.postMessage({ k, name: buckets[k].name, bytes, options, points }, [bytes.buffer]);
    };
    const received = (worker) => ({ data }) => {
      try {
        if (data.error) throw new Error(data.error);
        arrived.set(data.k, data.colors);
        while (arrived.has(added)) {
          counts.tilesDone += 1;
          run.addTile(added, arrived.get(added));
          arrived.delete(added++);
        }
        if (added === buckets.length) resolve();
        else send(worker);
      } catch (error) {
        reject(error);
      }
    };
    if (buckets.length === 0) resolve();
    for (const worker of pool) {
      worker.onmessage = received(worker);
      worker.onerror = (e) => reject(new Error(`colorsmooth: a tile worker failed: ${e.message ?? 'it did not load'}`));
      send(worker);
    }
  });
}

self.onmessage = async ({ data: { blob, reference, options, budget, folder, output } }) => {
  self.onmessage = null;
  let scratchHandle;
  let outputHandle;
  let decodedHandles = [];
  const workers = budget.workers ?? 1;
  const pool = Array.from({ length: workers }, () => new Worker(new URL('./tile-worker.js', import.meta.url), { type: 'module' }));
  try {
    await init();
    const root = await navigator.storage.getDirectory();
    const runs = await root.getDirectoryHandle('colorsmooth', { create: true });
    const dir = await runs.getDirectoryHandle(folder, { create: true });
    scratchHandle = await (await dir.getFileHandle('scratch', { create: true })).createSyncAccessHandle();
    outputHandle = await (await dir.getFileHandle(output, { create: true })).createSyncAccessHandle();
    outputHandle.truncate(0);
    const scratch = blockScratch(scratchHandle);
    // What the progress tells besides each pass's points: the input's
    // bytes read, the output's written, the tiles smoothed of those bucketed.
    const counts = { bytesRead: 0, bytesWritten: 0, tilesDone: 0, tilesBucketed: 0 };
    let last = 0;
    const progress = (pass, done, total) => {
      const now = performance.now();
      if (now - last > 100 || done === total) {
        last = now;
        self.postMessage({ type: 'progress', pass, done, total, ...counts });
      }
    };
    // With two workers or more, a LAZ whose chunks decode apart is decoded
    // over them first; else the scan decodes it and keeps its records.
    const ranges = workers > 1 ? decodeRanges(blobInput(blob, counts), workers) : null;
    if (ranges?.length > 1) {
      const names = await decodeApart(pool, blob, ranges, folder, counts, progress);
      decodedHandles = await Promise.all(names.map(async (name) => (await dir.getFileHandle(name)).createSyncAccessHandle()));
    }
    const decoded = decodedHandles.length ? concatenated(decodedHandles) : undefined;
    const run = new BudgetRun(blobInput(blob, counts), scratch, options, { ...budget, workers }, progress, decoded);
    // A reference's colors are copied once, before the plan (it counts their storage).
    if (reference) run.compareWith(blobInput(reference, { bytesRead: 0 }));
    // The page checks the storage the plan needs before the passes that fill it.
    const go = new Promise((resolve) => { self.onmessage = resolve; });
    const plan = run.report();
    plan.sample = run.sample();
    self.postMessage({ type: 'planned', report: plan });
    await go;
    const points = run.report().stats.points;
    for (let group = 0; group < run.groups; group++) {
      // A binary PLY's or PCD's records are bucketed over the workers.
      const jobs = workers > 1 ? run.bucketingJobs(group, workers) : null;
      const buckets = jobs ? await bucketApart(run, group, jobs, pool, blob, scratch, counts, progress) : run.bucketGroup(group);
      counts.tilesBucketed += buckets.length;
      await smoothGroup(run, buckets, scratch, pool, options, points, counts);
    }
    const report = run.finish(accessHandle(outputHandle, counts));
    run.free();
    report.scratchBytes = scratch.backingBytes() + decodedHandles.reduce((n, h) => n + h.getSize(), 0);
    for (const handle of [outputHandle, scratchHandle, ...decodedHandles]) handle.close();
    [outputHandle, scratchHandle, decodedHandles] = [null, null, []];
    await dir.removeEntry('scratch');
    for (const k of ranges?.length > 1 ? ranges.keys() : []) await dir.removeEntry(`decoded-${k}`);
    self.postMessage({ type: 'done', report });
  } catch (error) {
    for (const handle of [outputHandle, scratchHandle, ...decodedHandles]) handle?.close();
    self.postMessage({ type: 'error', message: error.message ?? String(error) });
  } finally {
    for (const worker of pool) worker.terminate();
  }
};
