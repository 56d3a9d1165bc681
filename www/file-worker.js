// The page's file worker: reads, parses and writes cloud files off the main
// thread, and keeps the open file (every element and property the filters do
// not touch) for the download. A file whose header declares more points than
// the page takes is refused from its first bytes, before its body is read.
import init, { declaredPoints, memoryBytes, parseCloud, plyFromCloud, writeCloud } from './pkg/colorsmooth.js';

/** How much of a file is read to find its declared point count. */
const HEAD_BYTES = 1 << 20;

const ready = init();

/** A wasm trap (a panic, or a stack overflow: a RangeError) rather than an error value. */
const isTrap = (e) => e instanceof WebAssembly.RuntimeError || e instanceof RangeError;
let current = null;

function summary(cloud) {
  return {
    length: cloud.length,
    width: cloud.width ?? null,
    height: cloud.height ?? null,
    container: cloud.container,
    format: cloud.format,
    copc: cloud.copc,
    elements: cloud.elements,
  };
}

/** The point count `file`'s header declares, from its first MiB; null when it does not say there. */
async function declaredIn(file) {
  try {
    return declaredPoints(new Uint8Array(await file.slice(0, HEAD_BYTES).arrayBuffer()));
  } catch {
    // A header longer than HEAD_BYTES (or a broken one): the full parse says what is wrong.
    return null;
  }
}

async function declared({ file }) {
  return { reply: { declared: await declaredIn(file) }, transfer: [] };
}

async function open({ file, maxPoints, reference }) {
  const declared = await declaredIn(file);
  const tooMany = (n) => new Error(`${file.name} has ${n.toLocaleString('en')} points; this page takes at most ${maxPoints.toLocaleString('en')} (the colorsmooth CLI takes any size: a LAS/LAZ/COPC, binary PLY or binary PCD file within a memory budget with \`colorsmooth smooth IN OUT --memory 2GiB\`)`);
  if (declared !== null && declared > maxPoints) throw tooMany(declared);
  let cloud;
  try {
    cloud = parseCloud(new Uint8Array(await file.arrayBuffer()));
  } catch (e) {
    if (isTrap(e)) throw e;
    throw new Error(`${file.name}: ${e.message}`);
  }
  if (cloud.length > maxPoints) {
    cloud.free();
    throw tooMany(cloud.length);
  }
  const colors = cloud.colors;
  const info = summary(cloud);
  if (reference) {
    cloud.free();
    return { reply: { ...info, colors }, transfer: [colors.buffer] };
  }
  const positions = cloud.positions;
  current?.free();
  current = cloud;
  return { reply: { ...info, positions, colors }, transfer: [positions.buffer, colors.buffer] };
}

/** A cloud made on the page (a sample) becomes the file to download. */
function adopt({ positions, colors, width, height }) {
  current?.free();
  current = plyFromCloud(positions, colors, width, height);
  return { reply: summary(current), transfer: [] };
}

function write({ colors, smoothed }) {
  if (!current) throw new Error('no cloud is open');
  const bytes = writeCloud(current, colors, current.format, smoothed);
  return { reply: { bytes }, transfer: [bytes.buffer] };
}

const handlers = { declared, open, adopt, write };

self.onmessage = async ({ data }) => {
  try {
    await ready;
    const { reply, transfer } = await handlers[data.type](data);
    self.postMessage({ id: data.id, ok: true, ...reply, memoryBytes: memoryBytes() }, transfer);
  } catch (e) {
    // A trap (a decoder's panic or stack overflow on a corrupt file) leaves
    // the instance unusable: say so, and let the page start a new worker.
    const trapped = isTrap(e);
    const name = data.file?.name ?? 'the file';
    const message = trapped ? `${name}: the decoder failed on corrupt data (${e.message}); the file worker was restarted` : (e?.message ?? String(e));
    self.postMessage({ id: data.id, ok: false, message, restart: trapped });
  }
};
