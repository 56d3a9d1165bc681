// The COPC viewer's worker (copc.html): opens the same COPC (a URL or the
// dropped File) and smooths a region at full resolution, off the page's
// thread; answers with the region's points before and after.
import { localPositions, openCopc } from '../lib/index.js';

let opened = null;

/** The same source, message after message: a URL, or a File (a new clone each time) by name, size and date. */
const sourceKey = (source) => (typeof source === 'string' ? source : `${source.name}|${source.size}|${source.lastModified}`);

self.onmessage = async ({ data }) => {
  const { source, box, options, id } = data;
  try {
    if (!opened || opened.key !== sourceKey(source)) {
      opened?.reader.free();
      opened = { key: sourceKey(source), reader: await openCopc(source) };
    }
    const { reader } = opened;
    const before = reader.bytesRead;
    const started = performance.now();
    const region = await reader.smoothRegion(box, options, { laz: true });
    const positions = localPositions(region.coordinates, reader.origin);
    const message = {
      id,
      positions,
      before: region.before,
      after: region.levels,
      laz: region.laz,
      points: region.levels.length / 3,
      haloPoints: region.haloPoints,
      nodesRead: region.nodesRead,
      convention: region.convention,
      bytesRead: reader.bytesRead - before,
      ms: performance.now() - started,
    };
    self.postMessage(message, [positions.buffer, region.before.buffer, region.levels.buffer, region.laz.buffer]);
  } catch (error) {
    self.postMessage({ id, error: error.message });
  }
};
