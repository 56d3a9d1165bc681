// Color maps for the scalar views, and the derived views themselves.

import { viridis } from './lib/index.js';

const STEPS = 256;
// Viridis (entropy, radius) from the core, the colormap of every picture the
// CLI and the lab draw; inferno-like (difference) from its 5 stops.
const INFERNO = [[0, 0, 4], [87, 16, 110], [188, 55, 84], [249, 142, 9], [252, 255, 164]];
const TABLES = {
  viridis: viridis(STEPS),
  inferno: Uint8Array.from({ length: 3 * STEPS }, (_, i) => {
    const x = (Math.floor(i / 3) / (STEPS - 1)) * (INFERNO.length - 1);
    const k = Math.min(Math.floor(x), INFERNO.length - 2);
    const a = INFERNO[k][i % 3];
    return Math.round(a + (INFERNO[k + 1][i % 3] - a) * (x - k));
  }),
};
const MISSING = [70, 70, 78];

/** The color of t in [0, 1] on ramp `name`. */
export function ramp(name, t) {
  const k = Math.round(Math.min(Math.max(t, 0), 1) * (STEPS - 1));
  return Array.from(TABLES[name].subarray(3 * k, 3 * k + 3));
}

/** Per-point values to colors; NaN -> gray. */
export function scalarColors(values, min, max, name) {
  const out = new Uint8Array(values.length * 3);
  const table = Array.from({ length: 256 }, (_, k) => ramp(name, k / 255));
  for (let i = 0; i < values.length; i++) {
    const v = values[i];
    const c = Number.isFinite(v) ? table[Math.round(((v - min) / (max - min || 1)) * 255) & 255] : MISSING;
    out[3 * i] = c[0];
    out[3 * i + 1] = c[1];
    out[3 * i + 2] = c[2];
  }
  return out;
}

/** Mean absolute band difference per point. */
export function difference(a, b) {
  const out = new Float32Array(a.length / 3);
  for (let i = 0; i < out.length; i++) {
    out[i] = (Math.abs(a[3 * i] - b[3 * i]) + Math.abs(a[3 * i + 1] - b[3 * i + 1]) + Math.abs(a[3 * i + 2] - b[3 * i + 2])) / 3;
  }
  return out;
}

/** The paper's Figure 2: points not smoothed in red, smoothed ones in gray levels of their color. */
export function maskColors(colors, smoothed) {
  const out = new Uint8Array(colors.length);
  for (let i = 0; i < smoothed.length; i++) {
    if (smoothed[i]) {
      const g = Math.round((colors[3 * i] + colors[3 * i + 1] + colors[3 * i + 2]) / 3);
      out[3 * i] = out[3 * i + 1] = out[3 * i + 2] = g;
    } else {
      out[3 * i] = 230;
      out[3 * i + 1] = 30;
      out[3 * i + 2] = 30;
    }
  }
  return out;
}

export function drawLegend(canvas, name) {
  const ctx = canvas.getContext('2d');
  for (let x = 0; x < canvas.width; x++) {
    const [r, g, b] = ramp(name, x / (canvas.width - 1));
    ctx.fillStyle = `rgb(${r},${g},${b})`;
    ctx.fillRect(x, 0, 1, canvas.height);
  }
}
