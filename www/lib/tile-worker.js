// A worker of a run within a memory budget that smooths tiles: each message
// is a tile's bucket (its bytes, moved here by the run's worker), smoothed
// by the binding's smoothBucket — the core code every run within a budget
// uses — and its colors sent back as bytes. Before the tiles, a LAZ's
// records are decoded over these workers, a range of chunks each, into a
// file of the run's folder (decodeRange): the run's scan reads them. A
// binary PLY's or PCD's group is bucketed over them, a range of records
// each (bucketPart): each bucket file's writes go back to the run's worker,
// which keeps them in its scratch space.
import init, { bucketPart, decodeRange, smoothBucket } from '../pkg/colorsmooth.js';
import { accessHandle, blobInput } from './worker-handles.js';

const ready = init();

/** A scratch space holding the one bucket `name` (`bytes`), read only. */
function bucketScratch(name, bytes) {
  const has = (asked) => {
    if (asked !== name) throw new Error(`no scratch file ${asked}`);
  };
  return {
    open(asked) {
      has(asked);
      return {
        size: () => bytes.length,
        read: (offset, length) => bytes.subarray(offset, Math.min(bytes.length, offset + length)),
      };
    },
    size(asked) {
      has(asked);
      return bytes.length;
    },
    locate: (asked) => `tile bucket ${asked}`,
  };
}

/** Least time between two progress messages, ms. */
const PROGRESS_EVERY_MS = 100;

/** Decodes `points` records from point `first` of `blob` into file `name` of run `folder`: the input's bytes read. */
async function decode({ blob, first, points, folder, name }) {
  const root = await navigator.storage.getDirectory();
  const dir = await (await root.getDirectoryHandle('colorsmooth')).getDirectoryHandle(folder);
  const handle = await (await dir.getFileHandle(name, { create: true })).createSyncAccessHandle();
  try {
    handle.truncate(0);
    const counts = { bytesRead: 0, bytesWritten: 0 };
    let last = 0;
    decodeRange(blobInput(blob, counts), first, points, accessHandle(handle, counts), (done) => {
      const now = performance.now();
      if (now - last < PROGRESS_EVERY_MS) return;
      last = now;
      self.postMessage({ type: 'decoding', done, bytesRead: counts.bytesRead });
    });
    handle.flush();
    return counts.bytesRead;
  } finally {
    handle.close();
  }
}

/** A scratch space whose files are made and written in the run's worker: each call posted to it (`{ type: 'create' | 'write' | 'remove', name, … }`). */
function postedScratch() {
  const file = (name) => (self.postMessage({ type: 'create', name }), {
    size: () => 0,
    write(offset, bytes) {
      const copy = bytes.slice();
      self.postMessage({ type: 'write', name, offset, bytes: copy }, [copy.buffer]);
    },
    truncate() {},
    close() {},
  });
  return {
    create: file,
    remove: (name) => self.postMessage({ type: 'remove', name }),
    locate: (name) => `the private file system's scratch file, ${name}`,
  };
}

/** Buckets `job`'s records of `blob`: its counts. */
function bucket({ blob, job }) {
  const counts = { bytesRead: 0 };
  let last = 0;
  return bucketPart(blobInput(blob, counts), job, postedScratch(), (pass, done) => {
    const now = performance.now();
    if (now - last < PROGRESS_EVERY_MS) return;
    last = now;
    self.postMessage({ type: 'bucketing', done: done - job.first, bytesRead: counts.bytesRead });
  });
}

self.onmessage = async ({ data: { decoding, bucketing, k, name, bytes, options, points } }) => {
  if (bucketing) {
    try {
      await ready;
      self.postMessage({ type: 'bucketed', counts: bucket(bucketing) });
    } catch (error) {
      self.postMessage({ error: error.message ?? String(error) });
    }
    return;
  }
  if (decoding) {
    try {
      await ready;
      self.postMessage({ type: 'decoded', bytesRead: await decode(decoding) });
    } catch (error) {
      self.postMessage({ error: error.message ?? String(error) });
    }
    return;
  }
  try {
    await ready;
    const colors = smoothBucket(bucketScratch(name, bytes), name, options, points);
    self.postMessage({ k, colors }, [colors.buffer]);
  } catch (error) {
    self.postMessage({ k, error: error.message ?? String(error) });
  }
};
