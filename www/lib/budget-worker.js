// The browser module worker of a run within a memory budget: a Blob read
// by slices (FileReaderSync), the scratch space in one private file system
// file (block-scratch.js), the output written to another, all through the
// wasm binding's BudgetRun — the core code `colorsmooth smooth --memory`
// runs, so the same bytes. Its tiles are smoothed by a pool of tile workers
// (tile-worker.js), several at once: each bucket's bytes move to a free
// worker and its colors come back; they are taken in, in order, as they
// arrive. The page holds the run's Web Lock (budget.js); stopping this
// worker stops its tile workers.
import init, { BudgetRun } from '../pkg/colorsmooth.js';
import { blockScratch } from './block-scratch.js';

/** A Blob as the binding's input handle; a File that changed or went away since it was picked is named (the core prefixes its name). */
function blobInput(blob, counts) {
  const reader = new FileReaderSync();
  const name = blob.name ?? 'input';
  return {
    name,
    size: () => blob.size,
    read(offset, length) {
      try {
        const bytes = new Uint8Array(reader.readAsArrayBuffer(blob.slice(offset, offset + length)));
        counts.bytesRead += bytes.length;
        return bytes;
      } catch (error) {
        if (error.name !== 'NotReadableError') throw error;
        throw new Error(`it can no longer be read (at byte ${offset}): the file changed or went away since it was picked; pick it again`);
      }
    },
  };
}

/** A sync access handle as the binding's output handle; `counts.bytesWritten` adds up its writes. */
function accessHandle(handle, counts) {
  return {
    size: () => handle.getSize(),
    read(offset, length) {
      const out = new Uint8Array(Math.max(0, Math.min(length, handle.getSize() - offset)));
      handle.read(out, { at: offset });
      return out;
    },
    readInto: (offset, target) => handle.read(target, { at: offset }),
    write(offset, bytes) {
      const written = handle.write(bytes, { at: offset });
      counts.bytesWritten += written;
      if (written !== bytes.length) throw new Error(`the private file system wrote ${written} of ${bytes.length} bytes (is it full?)`);
    },
    truncate: (length) => handle.truncate(length),
    flush: () => handle.flush(),
  };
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
      const bytes = scratch.take(buckets[k].name);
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
    const workers = budget.workers ?? 1;
    const run = new BudgetRun(blobInput(blob, counts), scratch, options, { ...budget, workers }, progress);
    // A reference's colors are copied once, before the plan (it counts their storage).
    if (reference) run.compareWith(blobInput(reference, { bytesRead: 0 }));
    // The page checks the storage the plan needs before the passes that fill it.
    const go = new Promise((resolve) => { self.onmessage = resolve; });
    const plan = run.report();
    plan.sample = run.sample();
    self.postMessage({ type: 'planned', report: plan });
    await go;
    const points = run.report().stats.points;
    const pool = Array.from({ length: workers }, () => new Worker(new URL('./tile-worker.js', import.meta.url), { type: 'module' }));
    try {
      for (let group = 0; group < run.groups; group++) {
        const buckets = run.bucketGroup(group);
        counts.tilesBucketed += buckets.length;
        await smoothGroup(run, buckets, scratch, pool, options, points, counts);
      }
    } finally {
      for (const worker of pool) worker.terminate();
    }
    const report = run.finish(accessHandle(outputHandle, counts));
    run.free();
    report.scratchBytes = scratch.backingBytes();
    outputHandle.close();
    scratchHandle.close();
    [outputHandle, scratchHandle] = [];
    await dir.removeEntry('scratch');
    self.postMessage({ type: 'done', report });
  } catch (error) {
    outputHandle?.close();
    scratchHandle?.close();
    self.postMessage({ type: 'error', message: error.message ?? String(error) });
  }
};
