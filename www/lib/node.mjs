// colorsmooth for Node (ES module): the wasm functions, loaded synchronously,
// and ColorSmoother over worker_threads.
import { createRequire } from 'node:module';
import os from 'node:os';
import { Worker } from 'node:worker_threads';
import { promises as fs } from 'node:fs';
import { ColorSmootherCore } from './color-smoother.js';
import { browserSource, copcOpener } from './copc-reader.js';

const wasm = createRequire(import.meta.url)('../pkg-node/colorsmooth.js');
// The wasm API: its one export list is the Rust binding's (crates/colorsmooth-wasm).
export * from '../pkg-node/colorsmooth.js';
// The names of the PLY-only API, kept: writePly writes any container, PlyCloud is a CloudFile.
export { writeCloud as writePly, CloudFile as PlyCloud } from '../pkg-node/colorsmooth.js';
/** SPEC.md's smoothing and noise defaults, from the Rust core. */
export const DEFAULT_OPTIONS = Object.freeze(wasm.defaultOptions());
export const DEFAULT_NOISE = Object.freeze(wasm.defaultNoise());
const { smoothFileWithinBudget: withinBudget } = createRequire(import.meta.url)('./node-files.cjs');

/** A path read with file reads; a file whose size or modification time changed since it was opened is named. */
function pathSource(path) {
  let opened = null;
  const stamp = (s) => `${s.size} bytes, modified ${s.mtime.toISOString()}`;
  return {
    name: path,
    async size() {
      opened = await fs.stat(path);
      return opened.size;
    },
    async read(offset, length) {
      const file = await fs.open(path);
      try {
        const now = await file.stat();
        if (stamp(now) !== stamp(opened)) throw new Error(`${path}: the file changed between reads (${stamp(opened)}, now ${stamp(now)}): open it again`);
        const bytes = new Uint8Array(length);
        const { bytesRead } = await file.read(bytes, 0, length, offset);
        if (bytesRead !== length) throw new Error(`${path}: asked for ${length} bytes at offset ${offset}, read ${bytesRead}`);
        return bytes;
      } finally {
        await file.close();
      }
    },
  };
}
/** A COPC read by its nodes from a path, a URL (range requests) or a Blob: its header, bounds and hierarchy; `smoothRegion(box, options)`. */
export const openCopc = copcOpener(wasm.CopcFile, (input, control) =>
  typeof input === 'string' && !/^[a-z]+:\/\//i.test(input) ? pathSource(input) : browserSource(input, control));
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
