// The browser module worker of a run within a memory budget: a Blob read
// by slices (FileReaderSync), the scratch space in one private file system
// file (block-scratch.js), the output written to another, all through the
// wasm binding's smoothWithinBudget — the core code `colorsmooth smooth
// --memory` runs, so the same bytes. The page holds the run's Web Lock
// (budget.js).
import init, { smoothWithinBudget } from '../pkg/colorsmooth.js';
import { blockScratch } from './block-scratch.js';

/** A Blob as the binding's input handle. */
function blobInput(blob) {
  const reader = new FileReaderSync();
  return {
    name: blob.name ?? 'input',
    size: () => blob.size,
    read: (offset, length) => new Uint8Array(reader.readAsArrayBuffer(blob.slice(offset, offset + length))),
  };
}

/** A sync access handle as the binding's output handle. */
function accessHandle(handle) {
  return {
    size: () => handle.getSize(),
    read(offset, length) {
      const out = new Uint8Array(Math.max(0, Math.min(length, handle.getSize() - offset)));
      handle.read(out, { at: offset });
      return out;
    },
    write(offset, bytes) {
      const written = handle.write(bytes, { at: offset });
      if (written !== bytes.length) throw new Error(`the private file system wrote ${written} of ${bytes.length} bytes (is it full?)`);
    },
    truncate: (length) => handle.truncate(length),
    flush: () => handle.flush(),
  };
}

self.onmessage = async ({ data: { blob, options, budget, folder, output } }) => {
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
    let last = 0;
    const progress = (pass, done, total) => {
      const now = performance.now();
      if (now - last > 100 || done === total) {
        last = now;
        self.postMessage({ type: 'progress', pass, done, total });
      }
    };
    const report = smoothWithinBudget(blobInput(blob), accessHandle(outputHandle), scratch, options, budget, progress);
    outputHandle.flush();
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
