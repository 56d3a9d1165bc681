// The browser's scratch space in one private file system file
// (www/lib/block-scratch.js), over an in-memory stand-in for a sync access
// handle: files read back what was written, a gap or an extension reads as
// zeros even in a reused block, and freed blocks are reused (the backing
// file grows to the peak, not the total).
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { blockScratch } from '../../www/lib/block-scratch.js';

/** A sync access handle's read and write over a growable buffer. */
function memoryBacking() {
  let bytes = new Uint8Array(0);
  return {
    read(out, { at }) {
      out.set(bytes.subarray(at, at + out.length));
      return Math.min(out.length, Math.max(0, bytes.length - at));
    },
    write(data, { at }) {
      if (at + data.length > bytes.length) {
        const grown = new Uint8Array(at + data.length);
        grown.set(bytes);
        bytes = grown;
      }
      bytes.set(data, at);
      return data.length;
    },
    length: () => bytes.length,
  };
}

test('scratch files read back their bytes, read zeros past what was written, and reuse freed blocks', () => {
  const backing = memoryBacking();
  const scratch = blockScratch(backing, 16);
  const a = scratch.create('a');
  const ones = new Uint8Array(40).fill(1);
  a.write(0, ones);
  a.write(50, new Uint8Array([7, 8, 9]));
  assert.equal(scratch.size('a'), 53);
  assert.deepEqual(Array.from(a.read(38, 15)), [1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 7, 8, 9]);
  assert.equal(a.read(50, 100).length, 3, 'a read stops at the end');
  scratch.remove('a');
  assert.throws(() => scratch.open('a'), /no scratch file a/);
  // Reused blocks hold the old ones; an extension reads as zeros.
  const b = scratch.create('b');
  b.truncate(40);
  assert.deepEqual(Array.from(b.read(0, 40)), new Array(40).fill(0));
  b.write(4, new Uint8Array([5]));
  b.truncate(2);
  b.truncate(8);
  assert.deepEqual(Array.from(b.read(0, 8)), [0, 0, 0, 0, 0, 0, 0, 0], 'shrunk then grown: zeros');
  assert.equal(scratch.backingBytes(), 4 * 16, 'four blocks at the peak (53 bytes), reused since');
  assert.deepEqual(scratch.held(), ['b']);
});
