// Shared by the JS tests: the parity input of tests/parity.rs, rebuilt through the package.
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';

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
