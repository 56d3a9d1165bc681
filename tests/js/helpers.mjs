// Shared by the JS tests: the parity input of tests/parity.rs, rebuilt through the package.
import { execFileSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';

export const root = new URL('../../', import.meta.url);
export const golden = JSON.parse(readFileSync(new URL('tests/golden/parity.json', root), 'utf8'));

export const sha256 = (bytes) => createHash('sha256').update(bytes).digest('hex');

/** kinect 96×72, depth noise seed 3, every 37th point NaN, gaussian σ 12 seed 1, salt & pepper ρ 0.03 seed 2. */
export function parityInput(cs) {
  const scene = cs.makeScene('kinect', 96, 72, 3, { depthNoise: true });
  const positions = scene.positions;
  for (let i = 0; i < positions.length / 3; i += 37) positions.fill(NaN, 3 * i, 3 * i + 3);
  const gaussian = cs.addNoise(positions, scene.cleanColors, { kind: 'gaussian', sigma: 12, seed: 1 });
  const noisy = cs.addNoise(positions, gaussian, { kind: 'salt-pepper', rho: 0.03, seed: 2 });
  return { positions, clean: scene.cleanColors, noisy };
}

export function positionBytes(positions) {
  return Buffer.from(positions.buffer, positions.byteOffset, positions.byteLength);
}

/** A scene as PLY with normals, alpha, ushort/float colors, a face list element and comments. */
export function richPly(cs, format, colorType) {
  const w = 64;
  const h = 48;
  const scene = cs.makeScene('depths', w, h, 5, { noise: { kind: 'gaussian', sigma: 15, seed: 9 } });
  const n = w * h;
  const header = [
    'ply',
    `format ${format} 1.0`,
    'comment written by the JS test',
    `obj_info num_cols ${w}`,
    `obj_info num_rows ${h}`,
    `element vertex ${n}`,
    'property float x', 'property float y', 'property float z',
    'property float nx', 'property float ny', 'property float nz',
    `property ${colorType} red`, `property ${colorType} green`, `property ${colorType} blue`,
    'property uchar alpha',
    'element face 2',
    'property list uchar int vertex_indices',
    'end_header',
    '',
  ].join('\n');
  const color = (v) => (colorType === 'uchar' ? v : colorType === 'ushort' ? v * 257 : v / 255);
  if (format === 'ascii') {
    const lines = [];
    for (let i = 0; i < n; i++) {
      const p = Array.from(scene.positions.subarray(3 * i, 3 * i + 3), (v) => (Number.isNaN(v) ? 'nan' : v));
      const c = Array.from(scene.colors.subarray(3 * i, 3 * i + 3), color);
      lines.push([...p, 0, 0, -1, ...c, 255].join(' '));
    }
    lines.push('3 0 1 2', '4 0 1 65 64');
    return new TextEncoder().encode(header + lines.join('\n') + '\n');
  }
  const size = colorType === 'uchar' ? 1 : colorType === 'ushort' ? 2 : 4;
  const stride = 24 + 3 * size + 1;
  const body = new DataView(new ArrayBuffer(n * stride + 13 + 17));
  const le = format === 'binary_little_endian';
  for (let i = 0; i < n; i++) {
    const o = i * stride;
    for (let k = 0; k < 3; k++) body.setFloat32(o + 4 * k, scene.positions[3 * i + k], le);
    body.setFloat32(o + 20, -1, le);
    for (let k = 0; k < 3; k++) {
      const v = color(scene.colors[3 * i + k]);
      const at = o + 24 + size * k;
      if (size === 1) body.setUint8(at, v);
      else if (size === 2) body.setUint16(at, v, le);
      else body.setFloat32(at, v, le);
    }
    body.setUint8(o + 24 + 3 * size, 255);
  }
  let o = n * stride;
  for (const face of [[0, 1, 2], [0, 1, 65, 64]]) {
    body.setUint8(o++, face.length);
    for (const v of face) {
      body.setInt32(o, v, le);
      o += 4;
    }
  }
  const bytes = new Uint8Array(header.length + body.byteLength);
  bytes.set(new TextEncoder().encode(header));
  bytes.set(new Uint8Array(body.buffer), header.length);
  return bytes;
}


/** The CLI's flags for a JS options object. */
export const cliFlags = (options) => Object.entries(options).flatMap(([k, v]) => [`--${k.replace(/[A-Z]/g, (c) => `-${c.toLowerCase()}`)}`, String(v)]);

/**
 * The files a run within a budget is checked on from JS, each with a tile
 * side and options: a real LAZ, a real COPC, a noisy binary PLY frame made
 * in `dir` by `cli`, and PCL's binary PCD.
 */
export function streamedCases(cli, dir) {
  const fixture = (name) => fileURLToPath(new URL(`tests/fixtures/${name}`, root));
  const ply = `${dir}/scene.ply`;
  execFileSync(cli, ['scene', ply, '--width', '160', '--height', '120', '--depth-noise']);
  execFileSync(cli, ['noise', ply, ply, '--kind', 'gaussian']);
  return [
    [fixture('lidar/pdal-laszip-generated.laz'), 400, { filter: 'gaussian', radius: 150 }],
    [fixture('lidar/pdal-1.2-with-color.copc.laz'), 1000, { method: 'discrimination', radius: 300, threshold: 3 }],
    [ply, 0.5, { filter: 'bilateral', method: 'variation', radius: 0.05 }],
    [fixture('pcl/frame_binary.pcd'), 0.4, { method: 'batch', radius: 0.03, seed: 5 }],
  ];
}
