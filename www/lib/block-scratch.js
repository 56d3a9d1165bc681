// A budget run's scratch space in one file of the origin-private file
// system. The run asks for its buckets and results by name at any moment,
// synchronously, but a worker can only create a private file system file
// asynchronously: so every scratch file is a chain of blocks of one file
// opened before the run (a sync access handle). Freed blocks are reused,
// so the backing file grows to the run's peak temporary space, not its
// total; bytes past a file's written end read as zeros, as a file's do.

/** The scratch space over the sync access handle `backing`, in blocks of `blockSize` bytes. */
export function blockScratch(backing, blockSize = 1 << 20) {
  const files = new Map();
  const free = [];
  let blocks = 0;
  const zeros = new Uint8Array(blockSize);

  // Writes or reads `bytes` at `offset` of `entry`, block by block.
  const each = (entry, offset, length, act) => {
    for (let done = 0; done < length;) {
      const at = offset + done;
      const within = at % blockSize;
      const n = Math.min(blockSize - within, length - done);
      act(entry.blocks[Math.floor(at / blockSize)] * blockSize + within, done, n);
      done += n;
    }
  };
  const grow = (entry, end) => {
    while (entry.blocks.length * blockSize < end) entry.blocks.push(free.pop() ?? blocks++);
  };
  const write = (entry, offset, bytes) => {
    grow(entry, offset + bytes.length);
    each(entry, offset, bytes.length, (at, done, n) => {
      const written = backing.write(bytes.subarray(done, done + n), { at });
      if (written !== n) throw new Error(`the private file system wrote ${written} of ${n} bytes (is it full?)`);
    });
    entry.size = Math.max(entry.size, offset + bytes.length);
  };
  // Extends `entry` to `end` with zeros (reused blocks hold old bytes).
  const zeroTo = (entry, end) => {
    while (entry.size < end) write(entry, entry.size, zeros.subarray(0, Math.min(blockSize - (entry.size % blockSize), end - entry.size)));
  };
  const handle = (entry) => ({
    size: () => entry.size,
    read(offset, length) {
      const out = new Uint8Array(Math.max(0, Math.min(entry.size, offset + length) - offset));
      each(entry, offset, out.length, (at, done, n) => backing.read(out.subarray(done, done + n), { at }));
      return out;
    },
    /** Fills `target` from `offset`: the bytes read (fewer past the end). */
    readInto(offset, target) {
      const n = Math.max(0, Math.min(entry.size, offset + target.length) - offset);
      each(entry, offset, n, (at, done, k) => backing.read(target.subarray(done, done + k), { at }));
      return n;
    },
    write(offset, bytes) {
      zeroTo(entry, offset);
      write(entry, offset, bytes);
    },
    truncate(length) {
      zeroTo(entry, length);
      entry.size = length;
      while ((entry.blocks.length - 1) * blockSize >= length && entry.blocks.length > 0) free.push(entry.blocks.pop());
    },
  });
  const entryOf = (name) => {
    const entry = files.get(name);
    if (!entry) throw new Error(`no scratch file ${name}`);
    return entry;
  };
  const remove = (name) => {
    const entry = files.get(name);
    if (entry) free.push(...entry.blocks);
    files.delete(name);
  };
  return {
    create(name) {
      remove(name);
      const entry = { blocks: [], size: 0 };
      files.set(name, entry);
      return handle(entry);
    },
    open: (name) => handle(entryOf(name)),
    size: (name) => entryOf(name).size,
    remove,
    /** File `name`'s bytes, the file removed (a bucket moved to another worker). */
    take(name) {
      const entry = entryOf(name);
      const bytes = handle(entry).read(0, entry.size);
      remove(name);
      return bytes;
    },
    locate: (name) => `the private file system's scratch file, ${name}`,
    /** Bytes the backing file holds (its peak use). */
    backingBytes: () => blocks * blockSize,
    /** Scratch files still held. */
    held: () => [...files.keys()],
  };
}
