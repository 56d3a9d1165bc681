// three.js geometries through the package, checked with the real `three`
// package: PLYLoader's normalized Uint8 linear colors and Float32 linear
// colors made from 8-bit sRGB, smoothed through ColorSmoother and the plain
// smooth(), against the native CLI on the same sRGB values (SPEC §9).
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { after, before, test } from 'node:test';
import * as THREE from 'three';
import * as cs from '../../www/lib/node.mjs';
import { richPly } from './helpers.mjs';
import { cliLevels, expectedLinearBytes, geometryOf, toLinear, toSrgbLevel } from './three-helpers.mjs';

const options = { filter: 'bilateral', method: 'discrimination', radius: 0.1, threshold: 5 };
let dir;
let pool;

before(() => {
  dir = mkdtempSync(join(tmpdir(), 'colorsmooth-three-'));
  pool = new cs.ColorSmoother({ workers: 2 });
});
after(() => {
  pool.terminate();
  rmSync(dir, { recursive: true, force: true });
});

const file = () => richPly(cs, 'binary_little_endian', 'uchar');

test("PLYLoader's normalized Uint8 linear colors: the CLI's result on the same sRGB values", async () => {
  const geometry = geometryOf(file());
  const attribute = geometry.getAttribute('color');
  assert.ok(attribute.array instanceof Uint8Array && attribute.normalized, 'three 0.187 keeps uchar colors as a normalized Uint8 attribute');
  const linear = attribute.array;
  const positions = geometry.getAttribute('position').array;

  const expected = expectedLinearBytes(positions, linear, options, dir);
  assert.ok(expected.some((v, i) => v !== linear[i]), 'the filter changed some colors');

  const fromPool = await pool.smooth(positions, attribute, options);
  assert.ok(fromPool.colors instanceof Uint8Array);
  assert.deepEqual(fromPool.colors, expected);
  assert.deepEqual(cs.smooth(positions, attribute, options).colors, expected);
  // The same bytes as a plain array need the color space said.
  assert.deepEqual(cs.smooth(positions, linear, options, { colorSpace: 'srgb-linear' }).colors, expected);
  assert.notDeepEqual(cs.smooth(positions, linear, options).colors, expected);
});

test('Float32 linear colors made from 8-bit sRGB give back exactly the CLI bytes', async () => {
  const bytes = file();
  const source = geometryOf(bytes);
  const fileLevels = cs.parsePly(bytes).colors;
  const linear = Float32Array.from(fileLevels, (s) => toLinear(s));
  const positions = source.getAttribute('position').array;
  const expected = cliLevels(bytes, options, dir);
  const back = (colors) => Uint8Array.from(colors, (v) => toSrgbLevel(v));

  const attribute = new THREE.Float32BufferAttribute(linear, 3);
  const fromPool = await pool.smooth(positions, attribute, options);
  assert.ok(fromPool.colors instanceof Float32Array);
  assert.deepEqual(back(fromPool.colors), expected);
  // Points whose color did not change keep their exact values.
  for (let i = 0; i < linear.length; i++) if (expected[i] === fileLevels[i]) assert.equal(fromPool.colors[i], linear[i]);
  assert.deepEqual(cs.smooth(positions, linear, options, { colorSpace: 'srgb-linear' }).colors, fromPool.colors);

  // Interleaved position + color, read through the attribute's layout.
  const n = positions.length / 3;
  const interleaved = new Float32Array(7 * n);
  for (let i = 0; i < n; i++) {
    interleaved.set(positions.subarray(3 * i, 3 * i + 3), 7 * i);
    interleaved.set(linear.subarray(3 * i, 3 * i + 3), 7 * i + 3);
    interleaved[7 * i + 6] = 1;
  }
  const buffer = new THREE.InterleavedBuffer(interleaved, 7);
  const rgba = new THREE.InterleavedBufferAttribute(buffer, 4, 3);
  const r = await pool.smooth(positions, rgba, options);
  assert.deepEqual(r.colors, fromPool.colors);
});

test('every level converts as three.js converts it, both ways', () => {
  const levels = Uint8Array.from({ length: 768 }, (_, i) => i % 256);
  const input = new cs.ColorInput(Float32Array.from(levels, (l) => toLinear(l)), { colorSpace: 'srgb-linear' });
  assert.deepEqual(input.levels, levels);
  input.free();
  const black = new cs.ColorInput(new Float32Array(768), { colorSpace: 'srgb-linear' });
  const decoded = black.finish(levels, new Uint8Array(256).fill(1));
  black.free();
  assert.deepEqual(Array.from(decoded), Array.from(levels, (l) => Math.fround(toLinear(l))));
});

test('colors that three.js cannot mean are refused with a message', () => {
  const positions = new Float32Array(9);
  assert.throws(() => cs.smooth(positions, new THREE.BufferAttribute(new Uint8Array(9), 3, false)), /not normalized/);
  assert.throws(() => cs.smooth(positions, new THREE.BufferAttribute(new Float32Array(6), 2)), /itemSize 2/);
  assert.throws(() => cs.smooth(positions, new Uint8Array(9), {}, { colorSpace: 'linear' }), /unknown color space "linear"; expected one of srgb, srgb-linear/);
  assert.throws(() => cs.smooth(positions, new Uint8Array(9), {}, { colour: 1 }), /unknown control key "colour"/);
  assert.throws(() => cs.smooth(positions, new Float32Array([0, NaN, 0, 0, 0, 0, 0, 0, 0])), /NaN at index 1/);
});
