// Viewers that stream (docs/viewers.md, SPEC §11), each recipe on the
// field's own client: a COPC node read by copc.js with its neighbour nodes
// as halo, a LAS tile parsed by loaders.gl's LASLoader with its neighbour
// tiles' points, and a three.js BufferGeometry chunk with its offset get,
// from `smoothOwn`, the colors the CLI's whole run writes for their points;
// the CLI's --region writes the whole run's points of a box as a plain LAZ
// that laspy reads.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, test } from 'node:test';
import { parse } from '@loaders.gl/core';
import { LASLoader } from '@loaders.gl/las';
import { Copc } from 'copc';
import * as THREE from 'three';
import * as cs from '../../www/lib/node.mjs';
import { cliFlags, root } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
const fixtures = fileURLToPath(new URL('tests/fixtures/lidar/', root));
const dir = mkdtempSync(join(tmpdir(), 'colorsmooth-viewers-'));
after(() => rmSync(dir, { recursive: true, force: true }));

// The COPC fixtures, with radii that give their points about ten neighbours.
const COPC_FILES = [
  ['pdal-1.2-with-color.copc.laz', 150],
  ['pdal-autzen_clip_native.copc.laz', 20],
  ['las-rs-autzen.copc.laz', 400],
];

/** Every node of a COPC with points, as copc.js lists them: key → node. */
async function copcNodes(file, copc) {
  const nodes = {};
  const pages = [copc.info.rootHierarchyPage];
  while (pages.length) {
    const page = await Copc.loadHierarchyPage(file, pages.pop());
    Object.assign(nodes, Object.fromEntries(Object.entries(page.nodes).filter(([, n]) => n.pointCount > 0)));
    pages.push(...Object.values(page.pages));
  }
  return nodes;
}

/** The points of `candidates` (positions and colors, flat) within `halo` of the box of `own` positions. */
function near(own, candidates, halo) {
  const low = [0, 1, 2].map((k) => Math.min(...own.filter((_, i) => i % 3 === k)) - halo[k]);
  const high = [0, 1, 2].map((k) => Math.max(...own.filter((_, i) => i % 3 === k)) + halo[k]);
  const positions = [];
  const colors = [];
  for (const { positions: p, colors: c } of candidates) {
    for (let i = 0; i < p.length / 3; i++) {
      const at = p.subarray(3 * i, 3 * i + 3);
      if ([0, 1, 2].every((k) => at[k] >= low[k] && at[k] <= high[k])) {
        positions.push(...at);
        colors.push(...c.subarray(3 * i, 3 * i + 3));
      }
    }
  }
  return { positions, colors };
}

/** `own` then `halo` points, as smoothOwn takes them. */
function ownThenHalo(own, halo) {
  return {
    positions: Float32Array.from([...own.positions, ...halo.positions]),
    colors: Uint8Array.from([...own.colors, ...halo.colors]),
  };
}

/** A node's points as copc.js decodes them: f64 coordinates and 16-bit colors. */
async function nodePoints(file, copc, node) {
  const view = await Copc.loadPointDataView(file, copc, node);
  const get = ['X', 'Y', 'Z', 'Red', 'Green', 'Blue'].map((d) => view.getter(d));
  const coordinates = new Float64Array(3 * view.pointCount);
  const values = new Uint16Array(3 * view.pointCount);
  for (let i = 0; i < view.pointCount; i++) {
    for (let k = 0; k < 3; k++) {
      coordinates[3 * i + k] = get[k](i);
      values[3 * i + k] = get[3 + k](i);
    }
  }
  return { coordinates, values, count: view.pointCount };
}

test('a COPC node read by copc.js, its neighbour nodes as halo, gets the colors of the CLI\'s whole run from smoothOwn', async () => {
  for (const [name, radius] of COPC_FILES) {
    const input = join(fixtures, name);
    for (const options of [
      { filter: 'bilateral', radius, sigmaC: 25 },
      { filter: 'lattice', radius },
    ]) {
      const output = join(dir, `whole-${options.filter}-${name}`);
      execFileSync(cli, ['smooth', input, output, ...cliFlags(options)]);
      const copc = await Copc.create(input);
      const smoothed = await Copc.create(output);
      const nodes = await copcNodes(input, copc);
      const points = Object.fromEntries(
        await Promise.all(Object.entries(nodes).map(async ([key, node]) => [key, await nodePoints(input, copc, node)])),
      );
      // The run's frame and convention: ⌊the header's minimum⌋, and the
      // convention decided over every value of the file.
      const origin = new Float64Array(copc.header.min.map(Math.floor));
      const all = Object.values(points);
      const values = new Uint16Array(all.reduce((n, p) => n + p.values.length, 0));
      all.reduce((at, p) => (values.set(p.values, at), at + p.values.length), 0);
      const convention = cs.colorConvention(values);
      const halo = cs.haloAlong(options);
      const outputNodes = await copcNodes(output, smoothed);
      const given = Object.fromEntries(
        Object.entries(points).map(([key, p]) => [key, cs.givenPoints(p.coordinates, origin, p.values, convention)]),
      );
      for (const [key, own] of Object.entries(points)) {
        // The halo: every point of the other nodes within the halo of the
        // own points' box, in the run's frame.
        const others = Object.entries(given).filter(([k]) => k !== key).map(([, g]) => g);
        const members = ownThenHalo(given[key], near(given[key].positions, others, halo));
        const out = cs.smoothOwn(members.positions, members.colors, own.count, options);
        assert.equal(out.colors.length, 3 * own.count);
        const written = await nodePoints(output, smoothed, outputNodes[key]);
        assert.deepEqual(cs.storedValues(out.colors, own.values, convention), written.values, `${name}, ${options.filter}: node ${key}`);
      }
    }
  }
});

/** laspy: a LAS cut into 2 × 2 tiles at its median x and y, as a survey comes; the tiles' point indices. */
const CUT_TILES = `
import sys, json, laspy, numpy as np
f = laspy.read(sys.argv[1])
mx, my = np.median(f.x), np.median(f.y)
tiles = []
for k, inside in enumerate([(f.x < mx) & (f.y < my), (f.x >= mx) & (f.y < my), (f.x < mx) & (f.y >= my), (f.x >= mx) & (f.y >= my)]):
    tile = laspy.LasData(f.header)
    tile.points = f.points[inside]
    tile.write(f"{sys.argv[2]}-{k}.las")
    tiles.append(np.flatnonzero(inside).tolist())
print(json.dumps(tiles))
`;

test('a LAS tile parsed by loaders.gl\'s LASLoader (fp64), its neighbour tiles\' points as halo, gets the colors of the CLI\'s whole run', async () => {
  for (const [name, radius] of [['pdal-1.2-with-color.las', 150], ['pdal-sample_c_thin.las', 3]]) {
    const input = join(fixtures, name);
    const options = { filter: 'bilateral', radius, sigmaC: 25 };
    const output = join(dir, `tiles-whole-${name}`);
    execFileSync(cli, ['smooth', input, output, ...cliFlags(options)]);
    const whole = cs.parseCloud(readFileSync(output)).colors;
    const base = join(dir, `tile-${name}`);
    const indices = JSON.parse(execFileSync('python3', ['-c', CUT_TILES, input, base], { encoding: 'utf8' }));
    // The convention decides how loaders.gl narrows the 16-bit colors:
    // as they are (8-bit files) or v / 256, truncated (v >> 8).
    const convention = cs.parseCloud(readFileSync(input)).container === 'LAS' && name.includes('sample_c') ? 'x256' : '8-bit';
    const colorDepth = convention === '8-bit' ? 8 : 16;
    const tiles = [];
    for (let k = 0; k < 4; k++) {
      const data = await parse(readFileSync(`${base}-${k}.las`).buffer, LASLoader, { las: { fp64: true, colorDepth }, worker: false });
      tiles.push(data);
    }
    // One origin for the set: ⌊the least of the tiles' header minima⌋.
    const origin = new Float64Array([0, 1, 2].map((k) => Math.floor(Math.min(...tiles.map((t) => t.loaderData.mins[k])))));
    const given = tiles.map((t) => ({
      positions: cs.localPositions(t.attributes.POSITION.value, origin),
      colors: Uint8Array.from(t.attributes.COLOR_0.value.filter((_, i) => i % 4 !== 3)),
    }));
    const halo = cs.haloAlong(options);
    given.forEach((own, k) => {
      const members = ownThenHalo(own, near(own.positions, given.filter((_, j) => j !== k), halo));
      const out = cs.smoothOwn(members.positions, members.colors, own.positions.length / 3, options);
      const expected = indices[k].flatMap((i) => [...whole.subarray(3 * i, 3 * i + 3)]);
      assert.deepEqual([...out.colors], expected, `${name}: tile ${k}`);
    });
  }
});

test('a three.js BufferGeometry chunk whose offset is the run\'s origin, its neighbour chunk as halo, gets the colors of the CLI\'s whole run', () => {
  const input = fileURLToPath(new URL('tests/fixtures/real/motorcycle_crop.ply', root));
  const options = { filter: 'lattice', radius: 0.0045 };
  const output = join(dir, 'three-whole.ply');
  execFileSync(cli, ['smooth', input, output, ...cliFlags(options)]);
  const whole = cs.parseCloud(readFileSync(output)).colors;
  // A viewer's two chunks of one scan (left and right of x = 0.16), each a
  // Points object placed at the run's origin: its positions are the run's.
  // A CloudFile's getters copy out of wasm memory: each is read once.
  const { positions, colors, origin } = cs.parseCloud(readFileSync(input));
  const cloud = { positions, colors, origin, length: positions.length / 3 };
  const chunks = [(x) => x < 0.16, (x) => x >= 0.16].map((side) => {
    const indices = [];
    for (let i = 0; i < cloud.length; i++) {
      const x = cloud.positions[3 * i] + cloud.origin[0];
      if (Number.isFinite(x) && side(x)) indices.push(i);
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(Float32Array.from(indices.flatMap((i) => [...cloud.positions.subarray(3 * i, 3 * i + 3)])), 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(Uint8Array.from(indices.flatMap((i) => [...cloud.colors.subarray(3 * i, 3 * i + 3)])), 3, true));
    const points = new THREE.Points(geometry);
    points.position.set(...cloud.origin);
    return { points, indices };
  });
  const halo = cs.haloAlong(options);
  const given = chunks.map(({ points }) => ({ positions: points.geometry.attributes.position.array, colors: points.geometry.attributes.color.array }));
  // Every chunk is smoothed before any is written back: a chunk's colors
  // are its neighbour's halo, and must be the input's.
  const smoothed = chunks.map(({ indices }, k) => {
    const members = ownThenHalo(given[k], near(given[k].positions, given.filter((_, j) => j !== k), halo));
    return cs.smoothOwn(members.positions, members.colors, indices.length, options).colors;
  });
  chunks.forEach(({ points, indices }, k) => {
    const color = points.geometry.attributes.color;
    color.array.set(smoothed[k]);
    color.needsUpdate = true;
    assert.deepEqual([...color.array], indices.flatMap((i) => [...whole.subarray(3 * i, 3 * i + 3)]), `chunk ${k}`);
  });
});

test('smoothOwn and its helpers name what is wrong with their arguments', () => {
  const one = new Float32Array(3);
  assert.throws(() => cs.smoothOwn(one, new Uint8Array(3), 2, {}), /2 own points of 1 given/);
  assert.throws(() => cs.smoothOwn(one, new Uint8Array(3), 1, { method: 'batch' }), /batch.*SPEC §11/);
  assert.throws(() => cs.smoothOwn(one, new Uint8Array(6), 1, {}), /length mismatch/);
  assert.throws(() => cs.givenPoints(new Float64Array(3), new Float64Array(2), new Uint16Array(3), 'x256'), /origin has 2 values, not 3/);
  assert.throws(() => cs.givenPoints(new Float64Array(3), new Float64Array(3), new Uint16Array(6), 'x256'), /1 points of coordinates but 2 of values/);
  assert.throws(() => cs.givenPoints(new Float64Array(3), new Float64Array(3), new Uint8Array(3), 'x256'), /values must be a Uint16Array/);
  assert.throws(() => cs.storedValues(new Uint8Array(3), new Uint16Array(3), '12-bit'), /unknown color convention "12-bit"/);
  // The conventions, each way.
  assert.equal(cs.colorConvention(new Uint16Array([0, 255, 17])), '8-bit');
  assert.equal(cs.colorConvention(new Uint16Array([0, 256, 512])), 'x256');
  assert.equal(cs.colorConvention(new Uint16Array([0, 257, 65535])), 'x257');
  assert.deepEqual([...cs.storedValues(new Uint8Array([1, 2, 255]), new Uint16Array([257, 256, 0]), 'x257')], [257, 514, 65535]);
  assert.deepEqual([...cs.givenPoints(new Float64Array([10.5, -1, 2]), new Float64Array([10, -2, 0]), new Uint16Array([512, 65535, 0]), 'x256').positions], [0.5, 1, 2]);
});

/** laspy: the region file holds exactly the whole run's points in the box, every dimension. */
const LASPY_REGION = `
import sys, laspy, numpy as np
whole, region = laspy.read(sys.argv[1]), laspy.read(sys.argv[2])
lo, hi = np.array(sys.argv[3].split(','), float)[:3], np.array(sys.argv[3].split(','), float)[3:]
inside = np.all([(lo[k] <= c) & (c <= hi[k]) for k, c in enumerate((whole.x, whole.y, whole.z))], axis=0)
assert region.header.point_count == len(region.points) == inside.sum(), (region.header.point_count, inside.sum())
assert not any(v.user_id == 'copc' for v in region.header.vlrs)
assert np.array_equal(np.sort(whole.points.array[inside]), np.sort(region.points.array))
assert np.allclose(region.header.mins, [region.x.min(), region.y.min(), region.z.min()])
print(int(inside.sum()), len(whole.points))
`;

test('the CLI\'s --region writes the whole run\'s points of the box as a plain LAZ that laspy reads, every dimension kept', () => {
  for (const [name, radius] of COPC_FILES.concat([['pdal-laszip-generated.laz', 150], ['pdal-extrabytes.las', 150]])) {
    const input = join(fixtures, name);
    const whole = join(dir, `region-whole-${name}`);
    const region = join(dir, `region-${name}`);
    const flags = cliFlags({ filter: 'gaussian', method: 'variation', radius });
    execFileSync(cli, ['smooth', input, whole, ...flags]);
    const [min, max] = execFileSync('python3', ['-c', 'import sys, laspy; h = laspy.read(sys.argv[1]).header; print(",".join(map(str, list(h.mins) + list(h.maxs))))', input], { encoding: 'utf8' })
      .trim().split(',').map(Number).reduce(([a, b], v, i) => (i < 3 ? [[...a, v], b] : [a, [...b, v]]), [[], []]);
    const box = [0, 1, 2].map((k) => min[k] + 0.25 * (max[k] - min[k])).concat([0, 1, 2].map((k) => min[k] + 0.75 * (max[k] - min[k]) + (k === 2 ? max[k] : 0)));
    const report = JSON.parse(execFileSync(cli, ['smooth', input, region, ...flags, '--region', box.join(','), '--json'], { encoding: 'utf8' }));
    const [inside] = execFileSync('python3', ['-c', LASPY_REGION, whole, region, box.join(',')], { encoding: 'utf8' }).trim().split(' ').map(Number);
    assert.equal(report.points, inside, name);
    assert.ok(inside > 0, name);
    assert.equal(report.copc_nodes !== null, name.includes('copc'), name);
  }
  // A box that holds no point names the header's bounds; batch is refused.
  const input = join(fixtures, 'pdal-1.2-with-color.copc.laz');
  const failed = (args) => {
    try {
      execFileSync(cli, args, { stdio: 'pipe' });
    } catch (e) {
      return e.stderr.toString();
    }
    assert.fail(`${args.join(' ')} succeeded`);
  };
  assert.match(failed(['smooth', input, join(dir, 'none.laz'), '--region', '0,0,0,1,1,1']), /header's bounds are .*holds none of the file's points/);
  assert.match(failed(['smooth', input, join(dir, 'none.laz'), '--region', '0,0,0,1,1']), /six numbers/);
  assert.match(failed(['smooth', input, join(dir, 'none.laz'), '--region', '0,0,0,1,-1,1']), /minimum at most its maximum/);
  assert.match(failed(['smooth', input, join(dir, 'none.laz'), '--method', 'batch', '--region', '0,0,0,1,1,1']), /batch.*SPEC §11/);
  assert.match(failed(['smooth', join(root.pathname, 'tests/fixtures/las/scan.ply'), join(dir, 'none.ply'), '--region', '0,0,0,1,1,1']), /LAS, LAZ or COPC/);
});
