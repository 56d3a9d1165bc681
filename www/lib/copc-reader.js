// A COPC read by its nodes (SPEC §11), as web scan viewers stream one: its
// head, chunk table and hierarchy fetched first, then for each region only
// the chunks of the nodes near it — by HTTP range requests for a URL, by
// slices for a Blob or File, by reads for a path in Node — all fetched
// before the core reads them, so nothing waits inside wasm and requests go
// out in parallel. A source that misbehaves ends in an error naming it:
// a server that ignores Range, a refused cross-origin request, a short
// answer, a file that changed between requests. Nothing is retried forever.

/** The first bytes fetched: a LAS header and its VLRs fit in most files. */
const FIRST_BYTES = 1 << 16;
/** Requests in flight at once for a region's nodes. */
const PARALLEL = 6;

/** An error of the source, named. */
function sourceError(name, message) {
  return new Error(`${name}: ${message}`);
}

/**
 * A URL read by range requests: `read(offset, length)` resolves exactly
 * those bytes; the size, ETag and Last-Modified of the first answer are
 * checked on every later one. Network errors and 5xx answers are retried
 * `retries` times, then named.
 */
export function urlSource(url, { retries = 2, fetchOptions = {} } = {}) {
  const name = String(url);
  let first = null;
  async function request(offset, length) {
    const headers = { ...fetchOptions.headers, Range: `bytes=${offset}-${offset + length - 1}` };
    for (let attempt = 0; ; attempt++) {
      let response;
      try {
        response = await fetch(url, { ...fetchOptions, headers, cache: 'no-store' });
      } catch (error) {
        if (attempt < retries) continue;
        throw sourceError(name, `could not be fetched (${error.message}): a network error, or a cross-origin request the server refused — it must answer this origin with Access-Control-Allow-Origin and expose Content-Range`);
      }
      if (response.status >= 500 && attempt < retries) {
        await response.body?.cancel();
        continue;
      }
      return response;
    }
  }
  async function read(offset, length) {
    const response = await request(offset, length);
    if (response.status === 200) {
      await response.body?.cancel();
      throw sourceError(name, 'the server ignored the Range header (it answered 200 with the whole file): a COPC is read by range requests; serve it from a server that answers them with 206');
    }
    if (response.status !== 206) {
      throw sourceError(name, `asked for bytes ${offset}–${offset + length - 1}, the server answered ${response.status} ${response.statusText}`);
    }
    const range = /^bytes (\d+)-(\d+)\/(\d+|\*)$/.exec(response.headers.get('Content-Range') ?? '');
    if (!range) {
      throw sourceError(name, 'the answer has no Content-Range the page can read (a server on another origin must list it in Access-Control-Expose-Headers)');
    }
    const total = range[3] === '*' ? null : Number(range[3]);
    const tag = { size: total, etag: response.headers.get('ETag'), modified: response.headers.get('Last-Modified') };
    if (first === null) {
      first = tag;
    } else {
      for (const [what, was, now] of [['size', first.size, tag.size], ['ETag', first.etag, tag.etag], ['Last-Modified', first.modified, tag.modified]]) {
        if (was !== null && now !== null && was !== now) {
          await response.body?.cancel();
          throw sourceError(name, `the file changed between requests (its ${what} was ${was}, now ${now}): open it again`);
        }
      }
    }
    const bytes = new Uint8Array(await response.arrayBuffer());
    if (Number(range[1]) !== offset || bytes.length !== length) {
      throw sourceError(name, `asked for ${length} bytes at offset ${offset}, the server sent ${bytes.length} at offset ${range[1]}`);
    }
    return bytes;
  }
  return {
    name,
    read,
    async size() {
      const head = await request(0, 1);
      if (head.status === 200) {
        await head.body?.cancel();
        throw sourceError(name, 'the server ignored the Range header (it answered 200 with the whole file): a COPC is read by range requests; serve it from a server that answers them with 206');
      }
      const total = /\/(\d+)$/.exec(head.headers.get('Content-Range') ?? '');
      await head.body?.cancel();
      if (head.status !== 206 || !total) {
        throw sourceError(name, head.status === 206
          ? 'the answer has no Content-Range the page can read, with the file\'s size (a server on another origin must list it in Access-Control-Expose-Headers)'
          : `the server answered ${head.status} ${head.statusText}`);
      }
      first = { size: Number(total[1]), etag: head.headers.get('ETag'), modified: head.headers.get('Last-Modified') };
      return first.size;
    },
  };
}

/** A Blob or File read by slices; a file changed on disk since it was chosen is named. */
export function blobSource(blob) {
  const name = blob.name || 'the Blob';
  return {
    name,
    async size() {
      return blob.size;
    },
    async read(offset, length) {
      try {
        return new Uint8Array(await blob.slice(offset, offset + length).arrayBuffer());
      } catch (error) {
        throw sourceError(name, `could not be read (${error.name}): the file changed or moved since it was opened; open it again`);
      }
    },
  };
}

/** Fetches `ranges` (`[offset, length]`) with at most PARALLEL requests at once. */
async function fetchAll(source, ranges) {
  const out = new Array(ranges.length);
  let next = 0;
  async function lane() {
    while (next < ranges.length) {
      const k = next++;
      out[k] = await source.read(ranges[k][0], ranges[k][1]);
    }
  }
  await Promise.all(Array.from({ length: Math.min(PARALLEL, ranges.length) }, lane));
  return out;
}

/** A COPC opened by its nodes: what `openCopc` resolves. */
class CopcReader {
  #file;
  #source;

  constructor(file, source, bytesRead) {
    this.#file = file;
    this.#source = source;
    /** Bytes fetched from the source so far. */
    this.bytesRead = bytesRead;
    /** The source's name, for messages. */
    this.name = source.name;
    // Read once: each of the wasm file's getters builds its value anew.
    /** The number of points. */
    this.points = file.points;
    /** ⌊the header's minimum⌋: the run's origin (SPEC §11). */
    this.origin = file.origin;
    /** The header's bounds, `{ min, max }`. */
    this.bounds = file.bounds;
    /** The nodes that hold points, in hierarchy order. */
    this.nodes = Object.freeze(file.nodes);
  }

  /**
   * The points of `box` (`[minx, miny, minz, maxx, maxy, maxz]`, the file's
   * coordinates, faces included) with the whole run's colors, from the
   * chunks of the nodes near it only. `control.colorConvention` gives the
   * file's convention ('8-bit', 'x256', 'x257'); without it the region
   * decides from the points it reads (`result.convention` names it).
   * `control.laz` adds the region as a plain LAZ.
   */
  async smoothRegion(box, options = {}, { colorConvention, laz = false } = {}) {
    const ranges = this.#file.piecesFor(Float64Array.from(box), options);
    const pieces = await fetchAll(this.#source, ranges);
    ranges.forEach(([offset], k) => this.#file.addPiece(offset, pieces[k]));
    this.bytesRead += pieces.reduce((n, p) => n + p.length, 0);
    try {
      return this.#file.smoothRegion(Float64Array.from(box), options, colorConvention, laz);
    } finally {
      for (const [offset] of ranges) this.#file.removePiece(offset);
    }
  }

  /**
   * The points of node `index` (of `nodes`) for a view: `positions`
   * (relative to `origin`) and `colors` (levels in `colorConvention`, or
   * decided from the node's values), fetched from its chunk alone.
   */
  async nodePoints(index, { colorConvention } = {}) {
    const node = this.nodes[index];
    if (!node) throw new RangeError(`node ${index} of ${this.nodes.length}`);
    const [bytes] = await fetchAll(this.#source, [[node.offset, node.bytes]]);
    this.bytesRead += bytes.length;
    this.#file.addPiece(node.offset, bytes);
    try {
      return this.#file.nodePoints(index, colorConvention);
    } finally {
      this.#file.removePiece(node.offset);
    }
  }

  free() {
    this.#file.free();
  }
}

/**
 * The opener of COPC files over one wasm build's `CopcFile`; `sourceOf`
 * turns what the caller passed into a source (`{ name, size(), read(offset,
 * length) }`).
 */
export function copcOpener(CopcFile, sourceOf) {
  return async function openCopc(input, control = {}) {
    const source = sourceOf(input, control);
    const size = await source.size();
    let first = await source.read(0, Math.min(size, FIRST_BYTES));
    let bytesRead = first.length;
    for (;;) {
      const ranges = CopcFile.framePieces(first, size);
      if (ranges.length === 1) {
        first = await source.read(0, Math.min(size, ranges[0][1]));
        bytesRead += first.length;
        continue;
      }
      const [, tail] = ranges;
      const held = tail[0] + tail[1] <= first.length;
      const rest = held ? first.subarray(tail[0], tail[0] + tail[1]) : await source.read(tail[0], tail[1]);
      bytesRead += held ? 0 : rest.length;
      const file = new CopcFile(source.name, size, [[0, first], [tail[0], rest]]);
      return new CopcReader(file, source, bytesRead);
    }
  };
}

/** A URL (string or URL) or a Blob, as a source. */
export function browserSource(input, control) {
  if (typeof Blob !== 'undefined' && input instanceof Blob) return blobSource(input);
  if (input instanceof URL || typeof input === 'string') return urlSource(input, control);
  if (input && typeof input.read === 'function' && typeof input.size === 'function') return input;
  throw new TypeError(`openCopc takes a URL, a Blob or File, or a source { name, size(), read(offset, length) }; got ${input === null ? 'null' : typeof input}`);
}
