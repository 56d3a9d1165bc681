// A worker of a run within a memory budget that smooths tiles: each message
// is a tile's bucket (its bytes, moved here by the run's worker), smoothed
// by the binding's smoothBucket — the core code every run within a budget
// uses — and its colors sent back as bytes.
import init, { smoothBucket } from '../pkg/colorsmooth.js';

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

self.onmessage = async ({ data: { k, name, bytes, options, points } }) => {
  try {
    await ready;
    const colors = smoothBucket(bucketScratch(name, bytes), name, options, points);
    self.postMessage({ k, colors }, [colors.buffer]);
  } catch (error) {
    self.postMessage({ k, error: error.message ?? String(error) });
  }
};
