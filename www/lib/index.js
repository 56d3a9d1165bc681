// colorsmooth for browsers (ES module, no bundler needed): the wasm functions,
// ready on import, and ColorSmoother over module Workers.
import init, { ColorInput, CopcFile, addStats, defaultNoise, defaultOptions, latticeSlabs } from '../pkg/colorsmooth.js';
import { ColorSmootherCore } from './color-smoother.js';
import { browserSource, copcOpener } from './copc-reader.js';
import { smoothBlobWithinBudget } from './budget.js';

await init();

// The wasm API: its one export list is the Rust binding's (crates/colorsmooth-wasm).
export * from '../pkg/colorsmooth.js';
// The names of the PLY-only API, kept: writePly writes any container, PlyCloud is a CloudFile.
export { writeCloud as writePly, CloudFile as PlyCloud } from '../pkg/colorsmooth.js';
// Files of any size: a Blob smoothed within a memory budget, in the private file system.
export { removeLeftoverRuns, smoothBlobWithinBudget, storageUse } from './budget.js';

/** A COPC read by its nodes from a URL (range requests) or a Blob: its header, bounds and hierarchy; `smoothRegion(box, options)`. */
export const openCopc = copcOpener(CopcFile, browserSource);

/** SPEC.md's smoothing and noise defaults, from the Rust core. */
export const DEFAULT_OPTIONS = Object.freeze(defaultOptions());
export const DEFAULT_NOISE = Object.freeze(defaultNoise());

function browserWorker() {
  const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  return {
    post: (message, transfer) => worker.postMessage(message, transfer),
    listen(onMessage, onError) {
      worker.onmessage = (e) => onMessage(e.data);
      worker.onerror = (e) => {
        e.preventDefault?.();
        onError(new Error(`colorsmooth worker failed: ${e.message || `${new URL('./worker.js', import.meta.url)} did not load, or the worker stopped`}`));
      };
    },
    terminate: () => worker.terminate(),
  };
}

/** Smooths in `workers` Web Workers (default: navigator.hardwareConcurrency). */
export class ColorSmoother extends ColorSmootherCore {
  constructor({ workers = globalThis.navigator?.hardwareConcurrency || 2 } = {}) {
    super({ workers, spawn: browserWorker, ColorInput, latticeSlabs, addStats });
  }

  /**
   * Smooths the file `blob` (LAS, LAZ, COPC, binary PLY or binary PCD, any
   * size) within `budget` (`{ memory, tileSize? }`), this smoother's
   * `workers` tiles at once: smoothBlobWithinBudget's `{ report, file,
   * remove }`, the output stored in the private file system.
   */
  smoothFile(blob, options, budget, control) {
    return smoothBlobWithinBudget(blob, options, { workers: this.workers, ...budget }, control);
  }
}
