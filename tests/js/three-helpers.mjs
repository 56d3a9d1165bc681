// Shared by the three.js tests: three's own color conversions, PLYLoader on
// bytes, and the native CLI's answer for a linear Uint8 attribute.
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import * as THREE from 'three';
import { PLYLoader } from 'three/examples/jsm/loaders/PLYLoader.js';
import * as cs from '../../www/lib/node.mjs';
import { root } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));

const color = new THREE.Color();
/** A linear value as an sRGB level, by three.js's conversion. */
export const toSrgbLevel = (linear) => {
  color.setRGB(linear, linear, linear, THREE.LinearSRGBColorSpace);
  return Math.round(Math.min(Math.max(color.getRGB({}, THREE.SRGBColorSpace).r, 0), 1) * 255);
};
/** An sRGB level as a linear value, by three.js's conversion. */
export const toLinear = (level) => color.setRGB(level / 255, 0, 0, THREE.SRGBColorSpace).r;

/** PLYLoader's geometry (its bounding-sphere warning about NaN holes silenced). */
export function geometryOf(bytes) {
  const warn = console.error;
  console.error = () => {};
  try {
    return new PLYLoader().parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength));
  } finally {
    console.error = warn;
  }
}

/** CLI arguments for smoothing options. */
export function cliArgs(o) {
  const args = ['--filter', o.filter, '--method', o.method ?? 'original', '--radius', String(o.radius)];
  if (o.threshold !== undefined) args.push('--threshold', String(o.threshold));
  return args;
}

/** The CLI's output colors (sRGB levels) for a PLY file's bytes, in `dir`. */
export function cliLevels(bytes, options, dir) {
  const inPath = join(dir, 'cli-in.ply');
  const outPath = join(dir, 'cli-out.ply');
  writeFileSync(inPath, bytes);
  execFileSync(cli, ['smooth', inPath, outPath, ...cliArgs(options)]);
  const out = cs.parsePly(readFileSync(outPath));
  const levels = out.colors;
  out.free();
  return levels;
}

/**
 * What a normalized Uint8 linear attribute must become: the CLI run on the
 * sRGB levels three.js gives for it, back as three.js would load the CLI's
 * file; values whose level stayed keep their bytes.
 */
export function expectedLinearBytes(positions, linear, options, dir) {
  const levels = Uint8Array.from(linear, (u) => toSrgbLevel(u / 255));
  const ply = cs.plyFromCloud(positions, levels);
  const smoothed = cliLevels(cs.writePly(ply, levels), options, dir);
  ply.free();
  return Uint8Array.from(linear, (u, i) => (smoothed[i] === levels[i] ? u : Math.round(toLinear(smoothed[i]) * 255)));
}
