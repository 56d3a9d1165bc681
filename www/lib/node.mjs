// colorsmooth for Node (ES module): the wasm functions, loaded synchronously,
// and ColorSmoother over worker_threads.
import { createRequire } from 'node:module';
import os from 'node:os';
import { Worker } from 'node:worker_threads';
import { ColorSmootherCore } from './color-smoother.js';

const wasm = createRequire(import.meta.url)('../pkg-node/colorsmooth.js');
// The wasm API: its one export list is the Rust binding's (crates/colorsmooth-wasm).
export * from '../pkg-node/colorsmooth.js';
// The names of the PLY-only API, kept: writePly writes any container, PlyCloud is a CloudFile.
export { writeCloud as writePly, CloudFile as PlyCloud } from '../pkg-node/colorsmooth.js';
/** SPEC.md's smoothing and noise defaults, from the Rust core. */
export const DEFAULT_OPTIONS = Object.freeze(wasm.defaultOptions());
export const DEFAULT_NOISE = Object.freeze(wasm.defaultNoise());
const { smoothFileWithinBudget: withinBudget } = createRequire(import.meta.url)('./node-files.cjs');
/** Smooths the file `input` into `output` within `memory` bytes: `colorsmooth smooth --memory`'s bytes. */
export const smoothFileWithinBudget = (input, output, options, budget) => withinBudget(wasm, input, output, options, budget);

function nodeWorker() {
  const worker = new Worker(new URL('./node-worker.mjs', import.meta.url));
  worker.unref(); // an idle pool never keeps the process alive
  return {
    post: (message, transfer) => worker.postMessage(message, transfer),
    listen(onMessage, onError) {
      worker.removeAllListeners('message').removeAllListeners('error');
      worker.on('message', onMessage).on('error', onError);
    },
    terminate: () => worker.terminate(),
  };
}

/** Smooths in `workers` worker threads (default: os.availableParallelism()). */
export class ColorSmoother extends ColorSmootherCore {
  constructor({ workers = os.availableParallelism() } = {}) {
    super({ workers, spawn: nodeWorker, ColorInput: wasm.ColorInput, latticeSlabs: wasm.latticeSlabs, addStats: wasm.addStats });
  }

  /**
   * Smooths the file at `input` into `output` within `budget` (`{ memory,
   * tileSize?, sample?, tempDir?, onProgress?, reference? }`): smoothFileWithinBudget, on the
   * calling thread, one tile at a time; resolves its report.
   */
  async smoothFile(input, output, options, budget) {
    return smoothFileWithinBudget(input, output, options, budget);
  }
}
