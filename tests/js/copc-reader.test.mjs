// openCopc (SPEC §11): a COPC read by its nodes from a path, a Blob and a
// local server that answers range requests, each region the CLI's --region
// bytes from the chunks of the nodes near it only; and the servers that
// misbehave — one ignoring Range, one answering short, one whose file
// changes between requests, one failing — each named, none retried forever.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { createServer } from 'node:http';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, before, test } from 'node:test';
import * as cs from '../../www/lib/node.mjs';
import { cliFlags, root } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
const fixtures = fileURLToPath(new URL('tests/fixtures/lidar/', root));
const dir = mkdtempSync(join(tmpdir(), 'colorsmooth-copc-reader-'));
const name = 'pdal-1.2-with-color.copc.laz';
const bytes = readFileSync(join(fixtures, name));

/** Requests seen, by mode. */
const seen = {};
/**
 * /MODE/FILE: good (206 for a Range), ignore-range (200 with the whole
 * body), short (206 one byte short), changing (a new ETag after the first
 * answer), flaky (500 for the first request, then good), down (500 always).
 */
const server = createServer((request, response) => {
  const [, mode] = request.url.split('/');
  seen[mode] = (seen[mode] ?? 0) + 1;
  if (mode === 'down' || (mode === 'flaky' && seen[mode] === 1)) {
    response.writeHead(500).end();
    return;
  }
  const etag = mode === 'changing' && seen[mode] > 2 ? '"v2"' : '"v1"';
  const range = /^bytes=(\d+)-(\d+)$/.exec(request.headers.range ?? '');
  if (!range || mode === 'ignore-range') {
    response.writeHead(200, { 'Content-Length': bytes.length, ETag: etag }).end(bytes);
    return;
  }
  const [start, end] = [Number(range[1]), Math.min(Number(range[2]), bytes.length - 1)];
  const body = bytes.subarray(start, end + 1 - (mode === 'short' ? 1 : 0));
  response.writeHead(206, { 'Content-Range': `bytes ${start}-${end}/${bytes.length}`, 'Content-Length': body.length, ETag: etag }).end(body);
});
let base;
before(async () => {
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  base = `http://127.0.0.1:${server.address().port}`;
});
after(() => {
  server.close();
  rmSync(dir, { recursive: true, force: true });
});

const options = { filter: 'bilateral', radius: 150, sigmaC: 25 };

test('a COPC region read by openCopc from a path, a Blob and a server of range requests is the CLI\'s --region, from the nodes near it', async () => {
  const path = join(fixtures, name);
  const sources = [path, new Blob([bytes]), `${base}/good/${name}`];
  const readers = await Promise.all(sources.map((s) => cs.openCopc(s)));
  const framed = readers.map((r) => r.bytesRead);
  assert.equal(readers[0].points, 1065);
  assert.deepEqual([...readers[0].origin], [635619, 848899, 406]);
  assert.equal(readers[0].nodes.length, 65);
  const { min, max } = readers[0].bounds;
  const at = (k, f) => min[k] + f * (max[k] - min[k]);
  for (const box of [
    [at(0, 0.1), at(1, 0.1), min[2] - 1, at(0, 0.35), at(1, 0.3), max[2] + 1],
    [at(0, 0.5), at(1, 0.4), at(2, 0.1), at(0, 0.9), at(1, 0.95), at(2, 0.8)],
  ]) {
    const region = join(dir, 'region.laz');
    execFileSync(cli, ['smooth', path, region, ...cliFlags(options), '--region', box.join(',')]);
    const expected = readFileSync(region);
    for (const [k, reader] of readers.entries()) {
      const before = reader.bytesRead;
      const result = await reader.smoothRegion(box, options, { laz: true });
      assert.deepEqual(Buffer.from(result.laz), expected, `${sources[k]}: the CLI's region`);
      assert.equal(result.levels.length, result.coordinates.length);
      // Only the chunks of the nodes that meet the box and its halo.
      const wanted = reader.nodes.filter((n) => [0, 1, 2].every((a) => n.min[a] <= box[a + 3] + options.radius * 1.01 && box[a] - options.radius * 1.01 <= n.max[a]));
      assert.ok(result.nodesRead <= wanted.length && result.nodesRead < reader.nodes.length, `${result.nodesRead} of ${wanted.length}`);
      assert.ok(reader.bytesRead - before <= wanted.reduce((n, node) => n + node.bytes, 0));
    }
  }
  // Framing read the head, the chunk table and the hierarchy: less than the file here (beside the path's 64 KiB first read).
  assert.ok(framed[2] <= bytes.length, `${framed[2]} bytes to frame`);
  readers.forEach((r) => r.free());
});

test('a server that ignores Range, answers short, changes its file or fails is named, and a failing one is retried a bounded number of times', async () => {
  await assert.rejects(cs.openCopc(`${base}/ignore-range/${name}`), /ignored the Range header \(it answered 200/);
  await assert.rejects(cs.openCopc(`${base}/short/${name}`), /asked for \d+ bytes at offset 0, the server sent \d+/);
  await assert.rejects(
    (async () => {
      const reader = await cs.openCopc(`${base}/changing/${name}`);
      const { min, max } = reader.bounds;
      await reader.smoothRegion([...min, ...max], options);
    })(),
    /the file changed between requests \(its ETag was "v1", now "v2"\)/,
  );
  const flaky = await cs.openCopc(`${base}/flaky/${name}`);
  assert.equal(flaky.points, 1065);
  await assert.rejects(cs.openCopc(`${base}/down/${name}`, { retries: 2 }), /answered 500/);
  assert.equal(seen.down, 3, 'one request and two retries');
  await assert.rejects(cs.openCopc('http://127.0.0.1:1/nothing.copc.laz', { retries: 1 }), /could not be fetched .*cross-origin request the server refused/);
  // Not a COPC; a region that is not six numbers; batch.
  await assert.rejects(cs.openCopc(join(fixtures, 'pdal-laszip-generated.laz')), /is not a COPC/);
  const reader = await cs.openCopc(join(fixtures, name));
  await assert.rejects(reader.smoothRegion([0, 0, 0, 1, 1], options), /a region is 6 numbers/);
  await assert.rejects(reader.smoothRegion([0, 0, 0, 1, 1, 1], { method: 'batch' }), /batch.*SPEC §11/);
  await assert.rejects(cs.openCopc(42), /openCopc takes a URL, a Blob/);
});
