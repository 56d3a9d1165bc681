// Files larger than memory from Node: the wasm binding's smoothWithinBudget
// over `fs` descriptors — the input read by offset, the output written to a
// temporary file renamed into place, the buckets and results in a temporary
// folder removed on every outcome. One implementation for node.mjs and
// node.cjs.
'use strict';
const fs = require('node:fs');
const path = require('node:path');

/** A file descriptor as the binding's file handle. */
function fileHandle(fd) {
  return {
    size: () => fs.fstatSync(fd).size,
    read(offset, length) {
      const bytes = Buffer.allocUnsafe(length);
      const n = fs.readSync(fd, bytes, 0, length, offset);
      return new Uint8Array(bytes.buffer, bytes.byteOffset, n);
    },
    write(offset, bytes) {
      let done = 0;
      while (done < bytes.length) done += fs.writeSync(fd, bytes, done, bytes.length - done, offset + done);
    },
    truncate: (length) => fs.ftruncateSync(fd, length),
    close: () => fs.closeSync(fd),
  };
}

/** A folder as the binding's scratch space. */
function folderScratch(dir) {
  const at = (name) => path.join(dir, name);
  return {
    create: (name) => fileHandle(fs.openSync(at(name), 'w+')),
    open: (name) => fileHandle(fs.openSync(at(name), 'r+')),
    size: (name) => fs.statSync(at(name)).size,
    remove: (name) => fs.rmSync(at(name)),
    locate: at,
  };
}

/**
 * Smooths the cloud file at `input` (LAS, LAZ, COPC, binary PLY or binary
 * PCD) into `output` within `memory` bytes, as `colorsmooth smooth IN OUT
 * --memory` does (the same bytes); the temporary files go to `tempDir`
 * (default: the output's folder); the input and the output are scored
 * against the file at `reference` if given (the same points). Gives the
 * run's report.
 */
function smoothFileWithinBudget(wasm, input, output, options = {}, { memory, tileSize, sample, tempDir, onProgress, reference } = {}) {
  const scratchDir = fs.mkdtempSync(path.join(tempDir ?? path.dirname(path.resolve(output)), '.colorsmooth-tiles-'));
  const partial = path.join(path.dirname(path.resolve(output)), `.${path.basename(output)}.partial-${process.pid}`);
  const source = { ...fileHandle(fs.openSync(input, 'r')), name: String(input) };
  let against;
  let finished = false;
  try {
    const sink = fileHandle(fs.openSync(partial, 'w+'));
    let report;
    try {
      if (reference !== undefined) against = { ...fileHandle(fs.openSync(reference, 'r')), name: String(reference) };
      report = wasm.smoothWithinBudget(source, sink, folderScratch(scratchDir), options, { memory, tileSize, sample }, onProgress, against);
    } finally {
      sink.close();
    }
    fs.renameSync(partial, output);
    finished = true;
    return report;
  } finally {
    source.close();
    against?.close();
    fs.rmSync(scratchDir, { recursive: true, force: true });
    if (!finished) fs.rmSync(partial, { force: true });
  }
}

module.exports = { smoothFileWithinBudget };
