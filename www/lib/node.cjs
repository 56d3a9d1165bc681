// colorsmooth for Node (CommonJS): the wasm functions, and ColorSmoother,
// whose implementation (an ES module) is loaded on first use.
'use strict';
const wasm = require('../pkg-node/colorsmooth.js');
const { smoothFileWithinBudget } = require('./node-files.cjs');

/** SPEC.md's smoothing and noise defaults, from the Rust core. */
const DEFAULT_OPTIONS = Object.freeze(wasm.defaultOptions());
const DEFAULT_NOISE = Object.freeze(wasm.defaultNoise());

class ColorSmoother {
  constructor(config = {}) {
    this._impl = import('./node.mjs').then((m) => new m.ColorSmoother(config));
    this._impl.catch(() => {});
  }
  async smooth(...args) {
    return (await this._impl).smooth(...args);
  }
  async terminate() {
    (await this._impl).terminate();
  }
  async smoothFile(...args) {
    return (await this._impl).smoothFile(...args);
  }
}

// The wasm API: its one export list is the Rust binding's (crates/colorsmooth-wasm).
module.exports = {
  ...wasm,
  // The names of the PLY-only API, kept: writePly writes any container, PlyCloud is a CloudFile.
  writePly: wasm.writeCloud,
  PlyCloud: wasm.CloudFile,
  DEFAULT_OPTIONS,
  DEFAULT_NOISE,
  ColorSmoother,
  /** Smooths the file `input` into `output` within `memory` bytes: `colorsmooth smooth --memory`'s bytes. */
  smoothFileWithinBudget: (input, output, options, budget) => smoothFileWithinBudget(wasm, input, output, options, budget),
  /** A COPC read by its nodes from a path, a URL or a Blob (the ES module's, loaded on first use). */
  openCopc: async (input, control) => (await import('./node.mjs')).openCopc(input, control),
};
