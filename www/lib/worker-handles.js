// The file handles the wasm binding reads and writes by offset, in a
// browser worker: a Blob read by slices (FileReaderSync), a private file
// system file through its sync access handle, and several such files read
// as one (the records that workers decoded, a range of chunks each).
// Shared by the run's worker (budget-worker.js) and its tile workers.

/**
 * Bytes a Blob input reads at once: each `FileReaderSync` read costs about
 * as much as 2 MiB of bytes (measured in headless Chromium: 150 MB in
 * 1 MiB slices 0.58 s, in 8 MiB slices 0.31 s), and the core asks for 1 MiB.
 */
const BLOB_READ_AHEAD = 8 << 20;

/** A Blob as the binding's input handle, read ahead; a File that changed or went away since it was picked is named (the core prefixes its name). */
export function blobInput(blob, counts) {
  const reader = new FileReaderSync();
  const name = blob.name ?? 'input';
  let [ahead, aheadAt] = [new Uint8Array(0), 0];
  const slice = (offset, length) => {
    try {
      const bytes = new Uint8Array(reader.readAsArrayBuffer(blob.slice(offset, offset + length)));
      counts.bytesRead += bytes.length;
      return bytes;
    } catch (error) {
      if (error.name !== 'NotReadableError') throw error;
      throw new Error(`it can no longer be read (at byte ${offset}): the file changed or went away since it was picked; pick it again`);
    }
  };
  return {
    name,
    size: () => blob.size,
    read(offset, length) {
      const end = Math.min(offset + length, blob.size);
      if (offset < aheadAt || end > aheadAt + ahead.length) {
        if (length >= BLOB_READ_AHEAD) return slice(offset, length);
        [ahead, aheadAt] = [slice(offset, BLOB_READ_AHEAD), offset];
      }
      return ahead.subarray(offset - aheadAt, Math.max(offset, end) - aheadAt);
    },
  };
}

/** A sync access handle as the binding's output handle; `counts.bytesWritten` adds up its writes. */
export function accessHandle(handle, counts) {
  return {
    size: () => handle.getSize(),
    read(offset, length) {
      const out = new Uint8Array(Math.max(0, Math.min(length, handle.getSize() - offset)));
      handle.read(out, { at: offset });
      return out;
    },
    readInto: (offset, target) => handle.read(target, { at: offset }),
    write(offset, bytes) {
      const written = handle.write(bytes, { at: offset });
      counts.bytesWritten += written;
      if (written !== bytes.length) throw new Error(`the private file system wrote ${written} of ${bytes.length} bytes (is it full?)`);
    },
    truncate: (length) => handle.truncate(length),
    flush: () => handle.flush(),
  };
}

/** Sync access handles read as one file, in order (read only). */
export function concatenated(handles) {
  const sizes = handles.map((h) => h.getSize());
  const total = sizes.reduce((a, b) => a + b, 0);
  const readInto = (offset, target) => {
    let [done, start] = [0, 0];
    for (const [k, size] of sizes.entries()) {
      const at = offset + done - start;
      if (done < target.length && at >= 0 && at < size) {
        done += handles[k].read(target.subarray(done, done + Math.min(target.length - done, size - at)), { at });
      }
      start += size;
    }
    return done;
  };
  return {
    size: () => total,
    readInto,
    read(offset, length) {
      const out = new Uint8Array(Math.max(0, Math.min(length, total - offset)));
      readInto(offset, out);
      return out;
    },
  };
}
