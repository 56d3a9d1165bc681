// Files of any size in the browser (SPEC §10): a Blob or File smoothed
// within a memory budget in a worker (budget-worker.js), its temporary
// files and its output in the origin-private file system — the bytes of
// `colorsmooth smooth IN OUT --memory`. Each run has a folder
// `colorsmooth/run-UUID` and holds a Web Lock of that name while the run
// works and while its output is kept: `removeLeftoverRuns` removes only the
// folders of closed tabs, never a live one's.

const RUNS = 'colorsmooth';
const lockName = (folder) => `colorsmooth:${folder}`;

async function runsFolder() {
  return (await navigator.storage.getDirectory()).getDirectoryHandle(RUNS, { create: true });
}

/** Removes run `folder`, retried for up to 10 s while a stopped worker's file handles close. */
async function removeFolder(folder) {
  const runs = await runsFolder();
  const started = performance.now();
  for (;;) {
    try {
      await runs.removeEntry(folder, { recursive: true });
      return;
    } catch (error) {
      if (error.name === 'NotFoundError') return;
      if (performance.now() - started > 10000) throw error;
      await new Promise((r) => setTimeout(r, 25));
    }
  }
}

/**
 * Smooths `blob` (LAS, LAZ, COPC, binary PLY or binary PCD) within
 * `budget` (`{ memory: bytes, tileSize?, workers?, sample? }`: `workers`
 * tiles are smoothed at once, each in its worker, sharing the budget,
 * default 1; `sample` points are kept for a viewer, default none).
 * Resolves to `{ report, file, remove }`: `file` is the output, a
 * disk-backed File in the private file system (download it, or write it
 * where the user picks), kept until `remove()`; `report.sample` is the
 * sample before and after. `onPlanned(report)` gets the plan once the
 * input is scanned (tiles, planned peak, temporary space, the neighbours
 * a point has by the scan's estimate, the sample before the run);
 * `onProgress({ pass, done, total, bytesRead, bytesWritten, tilesDone,
 * tilesBucketed })` follows the passes (points, the input's bytes read,
 * the output's written, tiles smoothed of those bucketed so far); aborting
 * `signal` stops the workers and removes everything the run made. With a
 * `reference` Blob (a file of the same points) the input and the output
 * are scored against it over every point: `report.againstReference`.
 */
export async function smoothBlobWithinBudget(blob, options, budget, { onProgress, onPlanned, signal, reference } = {}) {
  const folder = `run-${crypto.randomUUID()}`;
  let release;
  const held = new Promise((r) => { release = r; });
  await new Promise((acquired) => navigator.locks.request(lockName(folder), () => { acquired(); return held; }));
  const worker = new Worker(new URL('./budget-worker.js', import.meta.url), { type: 'module' });
  const remove = async () => {
    try {
      await removeFolder(folder);
    } finally {
      release();
    }
  };
  try {
    const report = await new Promise((resolve, reject) => {
      worker.onmessage = ({ data }) => {
        if (data.type === 'progress') onProgress?.(data);
        else if (data.type === 'planned') {
          onPlanned?.(data.report);
          roomFor(data.report, blob).then(() => worker.postMessage({ type: 'go' }), reject);
        }
        else if (data.type === 'done') resolve(data.report);
        else reject(new Error(data.message));
      };
      worker.onerror = (e) => reject(new Error(`colorsmooth: the budget worker failed: ${e.message ?? 'it did not load'}`));
      if (signal?.aborted) reject(new DOMException('the run was cancelled', 'AbortError'));
      signal?.addEventListener('abort', () => reject(new DOMException('the run was cancelled', 'AbortError')), { once: true });
      worker.postMessage({ blob, reference, options, budget, folder, output: 'output' });
    });
    worker.terminate();
    const dir = await (await runsFolder()).getDirectoryHandle(folder);
    const file = await (await dir.getFileHandle('output')).getFile();
    return { report, file, remove };
  } catch (error) {
    worker.terminate();
    // The run's error, not the removal's, is the one to tell.
    await remove().catch(() => {});
    throw error;
  }
}

const MIB = 2 ** 20;
/** A size as people read it: GiB, MiB or KiB. */
export const bytesText = (bytes) => {
  if (bytes >= 1024 * MIB) return `${(bytes / 1024 / MIB).toFixed(2)} GiB`;
  return bytes >= MIB ? `${(bytes / MIB).toFixed(1)} MiB` : `${(bytes / 1024).toFixed(1)} KiB`;
};

/**
 * Resolves when the private file system has room for the planned run: its
 * temporary files (`plannedTempBytes`: the results and the largest group's
 * buckets) and an output about the input's size; else rejects with both
 * figures.
 */
async function roomFor(plan, blob) {
  const { usage, quota } = await navigator.storage.estimate();
  const need = plan.plannedTempBytes + blob.size;
  // The results file is made already: the usage counts it.
  const free = quota - usage + 4 * plan.stats.points;
  if (free < need) {
    throw new Error(`colorsmooth: ${blob.name ?? 'the input'} needs about ${bytesText(need)} of browser storage `
      + `(temporary files ${bytesText(plan.plannedTempBytes)}, the output about ${bytesText(blob.size)}); `
      + `${bytesText(Math.max(0, free))} of the quota's ${bytesText(quota)} is free. Free some browser storage, or use the CLI.`);
  }
}

/** Removes the run folders that no live tab holds (a tab closed mid-run). */
export async function removeLeftoverRuns() {
  const held = new Set(((await navigator.locks.query()).held ?? []).map((lock) => lock.name));
  const runs = await runsFolder();
  const removed = [];
  for await (const name of runs.keys()) {
    if (!held.has(lockName(name))) {
      await removeFolder(name);
      removed.push(name);
    }
  }
  return removed;
}

/** Bytes the private file system holds for this origin, and its quota. */
export async function storageUse() {
  const { usage, quota } = await navigator.storage.estimate();
  return { usage, quota };
}
