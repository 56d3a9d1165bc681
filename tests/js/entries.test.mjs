// The Node entry points (ESM and CJS) and bit-for-bit parity of the shipped
// wasm with the native golden vectors.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { test } from 'node:test';
import * as esm from '../../www/lib/node.mjs';
import { golden, parityInput, positionBytes, sha256 } from './helpers.mjs';

const cjs = createRequire(import.meta.url)('../../www/lib/node.cjs');
const EXPORTS = ['smooth', 'uqi', 'windowedUqi', 'declaredPoints', 'parseCloud', 'parsePly', 'writeCloud', 'writePly', 'plyFromCloud', 'addNoise', 'makeScene', 'entropyMap', 'scenes', 'Smoother', 'CloudFile', 'PlyCloud', 'ColorInput', 'latticeSlabs', 'ColorSmoother', 'defaultNoise', 'defaultSigmaS', 'rangesFor', 'validPoints', 'viridis', 'memoryBytes', 'optionTable', 'addStats'];

test('ESM and CJS expose the same API and SPEC defaults', () => {
  for (const name of EXPORTS) {
    assert.equal(typeof esm[name], 'function', `esm ${name}`);
    assert.equal(typeof cjs[name], 'function', `cjs ${name}`);
  }
  assert.deepEqual(Object.keys(esm).sort(), Object.keys(cjs).sort(), 'one export list');
  const noise = { sigma: 10, rho: 0.05, a: -0.5, b: 0, c: 0, seed: 1 };
  assert.deepEqual({ ...esm.DEFAULT_NOISE }, noise);
  assert.deepEqual({ ...cjs.DEFAULT_NOISE }, noise);
  const spec = { filter: 'bilateral', method: 'original', radius: 0.03, sigmaS: null, sigmaC: 5, range: 'band', threshold: 4, seed: 0, maxPairs: 4e9 };
  assert.deepEqual({ ...esm.DEFAULT_OPTIONS }, spec);
  assert.deepEqual({ ...cjs.DEFAULT_OPTIONS }, spec);
  assert.deepEqual(esm.scenes().map((s) => s.name), ['kinect', 'office', 'room', 'depths', 'kinect-natural', 'office-natural', 'room-natural']);
});

test('index.d.ts declares exactly the options of the core\'s table, with their defaults', () => {
  const table = esm.optionTable();
  assert.deepEqual(table.map((o) => o.name), Object.keys(esm.DEFAULT_OPTIONS), 'DEFAULT_OPTIONS is the table');
  for (const o of table) assert.equal(esm.DEFAULT_OPTIONS[o.name], o.default, o.name);
  const types = readFileSync(new URL('../../www/lib/index.d.ts', import.meta.url), 'utf8');
  const declared = types.match(/export interface SmoothOptions \{([^}]*)\}/)[1];
  const keys = [...declared.matchAll(/^\s*(\w+)\?:/gm)].map((m) => m[1]);
  assert.deepEqual(keys, table.map((o) => o.name), 'SmoothOptions in index.d.ts, in the table\'s order');
  for (const o of table.filter((o) => o.kind === 'name')) {
    const union = types.match(new RegExp(`export type ${o.name === 'range' ? 'ColorRange' : o.name[0].toUpperCase() + o.name.slice(1)} = ([^;]*);`))[1];
    assert.deepEqual([...union.matchAll(/'([^']*)'/g)].map((m) => m[1]), o.choices, `${o.name}'s names`);
  }
  assert.equal(table.find((o) => o.name === 'maxPairs').flag, '--max-pairs');
});

test('the package reproduces the native golden vectors bit for bit', () => {
  for (const [name, cs] of [['esm', esm], ['cjs', cjs]]) {
    const input = parityInput(cs);
    assert.equal(sha256(positionBytes(input.positions)), golden.input.positions_sha256, `${name} positions`);
    assert.equal(sha256(input.clean), golden.input.clean_sha256, `${name} clean`);
    assert.equal(sha256(input.noisy), golden.input.noisy_sha256, `${name} noisy`);
    for (const c of golden.cases) {
      const out = cs.smooth(input.positions, input.noisy, c.options);
      assert.equal(sha256(out.colors), c.colors_sha256, `${name} ${c.case}`);
      assert.equal(out.stats.smoothed, c.smoothed, c.case);
      assert.equal(out.stats.seeds, c.seeds, c.case);
      assert.equal(out.stats.neighborsVisited, c.neighbors_visited, c.case);
      assert.equal(cs.uqi(input.clean, out.colors, input.positions).uqi, c.uqi, c.case);
      assert.equal(cs.windowedUqi(input.clean, out.colors, null, 96, 72).uqi, c.uqi_windowed, c.case);
    }
  }
});

test('the rules every front end takes from the core', () => {
  assert.equal(esm.defaultSigmaS('bilateral', 0.06), 0.06);
  assert.equal(esm.defaultSigmaS('lattice', 0.06), 0.02);
  assert.deepEqual(esm.rangesFor('bilateral'), ['band', 'rgb']);
  assert.deepEqual(esm.rangesFor('lattice'), ['rgb', 'none']);
  assert.deepEqual(esm.rangesFor('mean'), ['band', 'rgb', 'none']);
  assert.throws(() => esm.rangesFor('box'), /unknown filter "box"/);
  const positions = new Float32Array([0, 0, 0, NaN, 0, 0, 0, Infinity, 0, 0, 0, NaN, 1, 2, 3]);
  assert.deepEqual([...esm.validPoints(positions)], [1, 0, 0, 0, 1]);
  const ramp = esm.viridis(5);
  assert.deepEqual([...ramp.subarray(0, 3)], [68, 1, 84]);
  assert.deepEqual([...ramp.subarray(12, 15)], [253, 231, 37]);
});

test('Smoother ranges, one or several a call, are slices of the whole run', () => {
  const { positions, noisy } = parityInput(esm);
  for (const method of ['original', 'variation', 'batch']) {
    const options = { filter: 'gaussian', method, radius: 0.1 };
    const whole = esm.smooth(positions, noisy, options);
    const s = new esm.Smoother(positions, noisy, options);
    const cut = 1234;
    const a = s.run(0, cut);
    const b = s.run(cut, s.length);
    assert.deepEqual(Buffer.concat([a.colors, b.colors]), Buffer.from(whole.colors), method);
    assert.throws(() => s.run(5, s.length + 1), /outside the cloud/);
    // Several ranges in one call: their slices one after another.
    const both = s.runRanges(Uint32Array.of(cut, s.length, 0, cut));
    assert.deepEqual(Buffer.from(both.colors), Buffer.concat([b.colors, a.colors]), method);
    assert.equal(both.stats.points, s.length, method);
    assert.throws(() => s.runRanges(Uint32Array.of(0, 5, 9)), /ranges has 3 values, not start, end pairs/);
    assert.throws(() => s.runRanges(Uint32Array.of(0, 5, 9, 4)), /range 9\.\.4 is outside the cloud/);
    s.free();
  }
});

test('bad inputs throw Errors that name the problem', () => {
  const { positions, noisy } = parityInput(esm);
  const cases = [
    [() => esm.smooth(positions, noisy, { radius: -1 }), /radius = -1/],
    [() => esm.smooth(positions, noisy, { radius: 'big' }), /radius must be a number, got the string "big"/],
    [() => esm.smooth(positions, noisy, { radious: 0.1 }), /unknown option key "radious"/],
    [() => esm.smooth(positions, noisy, { filter: 'box' }), /unknown filter "box"/],
    [() => esm.smooth(positions, noisy, { threshold: 9 }), /threshold/],
    [() => esm.smooth(positions, noisy, { sigmaC: 0 }), /invalid parameter sigmaC = 0/],
    [() => esm.smooth(Array.from(positions), noisy, {}), /positions must be a Float32Array/],
    [() => esm.smooth(positions, noisy.subarray(0, 30), {}), /length mismatch/],
    [() => esm.smooth(positions.subarray(0, 4), noisy, {}), /not a multiple of 3/],
    [() => esm.uqi(noisy, noisy.subarray(3)), /length mismatch|have/],
    [() => esm.uqi(noisy.subarray(0, 3), noisy.subarray(0, 3)), /at least 2 points/],
    [() => esm.parsePly(new TextEncoder().encode('ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n')), /no `y`/],
    [() => esm.parsePly('ply'), /Uint8Array or an ArrayBuffer/],
    [() => esm.addNoise(positions, noisy, { kind: 'salt-pepper', rho: 2 }), /rho = 2/],
    [() => esm.addNoise(positions, noisy, { kind: 'pink' }), /unknown noise kind "pink"/],
    [() => esm.makeScene('moon', 10, 10), /unknown scene "moon"/],
    [() => esm.entropyMap(positions, noisy, 0), /radius = 0/],
  ];
  for (const [call, message] of cases) {
    assert.throws(call, (e) => e instanceof Error && message.test(e.message), String(message));
  }
});

test('seeds may be numbers or BigInts', () => {
  const { positions, noisy } = parityInput(esm);
  const a = esm.smooth(positions, noisy, { method: 'batch', radius: 0.1, seed: 7 });
  const b = esm.smooth(positions, noisy, { method: 'batch', radius: 0.1, seed: 7n });
  assert.deepEqual(a.colors, b.colors);
  assert.throws(() => esm.smooth(positions, noisy, { method: 'batch', seed: 1.5 }), /seed must be a non-negative integer/);
});
