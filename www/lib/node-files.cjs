// Files larger than memory from Node: the wasm binding's smoothWithinBudget
// over `fs` descriptors — the input read by offset, the output written to a
// temporary file renamed into place, the buckets and results in a temporary
// folder removed on every outcome. One implementation for node.mjs and
// node.cjs.
'use strict';
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');
const { threadId } = require('node:worker_threads');

/** This host's name as the CLI writes it in temporary names. */
const host = (os.hostname() || 'host').replace(/[^A-Za-z0-9._]/g, '_');

/** The temporary names' `HOST-PID` tail, shared with the CLI (which removes a dead run's leftovers too). */
const runTag = () => `${host}-${process.pid}`;

/** True unless process `pid` is known to have ended. */
function isAlive(pid) {
  try {
    process.kill(pid, 0);
    return true;
  } catch (error) {
    return error.code !== 'ESRCH';
  }
}

/** The markers of the temporary names, each followed by `HOST-PID` (the CLI's). */
const TEMPORARY_MARKERS = ['.partial-', '.colorsmooth-tiles-', '.colorsmooth-merge-'];

/** Removes from `folder` the temporary folders and files of runs of this host that have ended (killed before they could clean up). */
function removeDeadLeftovers(folder) {
  let names;
  try {
    names = fs.readdirSync(folder);
  } catch {
    return;
  }
  for (const name of names) {
    const marker = TEMPORARY_MARKERS.find((m) => name.startsWith('.') && name.includes(m));
    if (!marker) continue;
    const tag = name.slice(name.lastIndexOf(marker) + marker.length);
    const [of, pid] = [tag.slice(0, tag.lastIndexOf('-')), Number(tag.slice(tag.lastIndexOf('-') + 1))];
    if (of !== host || !Number.isInteger(pid) || pid <= 0 || pid === process.pid || isAlive(pid)) continue;
    fs.rmSync(path.join(folder, name), { recursive: true, force: true });
  }
}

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
 * (default: the output's folder), named by host and process so that a
 * later run (or the CLI) removes them if this one is killed; the input and the output are scored
 * against the file at `reference` if given (the same points). Gives the
 * run's report.
 */
function smoothFileWithinBudget(wasm, input, output, options = {}, { memory, tileSize, sample, tempDir, onProgress, reference } = {}) {
  const [outputDir, scratchParent] = [path.dirname(path.resolve(output)), tempDir ?? path.dirname(path.resolve(output))];
  for (const folder of new Set([outputDir, scratchParent])) removeDeadLeftovers(folder);
  // Named by host and process as the CLI names its own (a thread of its own
  // before the marker: runs in worker threads of one process apart).
  const scratchDir = path.join(scratchParent, `.t${threadId}.colorsmooth-tiles-${runTag()}`);
  // A folder of this name can only be an ended process's of the same pid
  // (a container's pid 1 restarted): this thread runs one file at a time.
  fs.rmSync(scratchDir, { recursive: true, force: true });
  fs.mkdirSync(scratchDir);
  const partial = path.join(outputDir, `.t${threadId}.${path.basename(output)}.partial-${runTag()}`);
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
