// colorsmooth for Node (CommonJS): the wasm functions, and ColorSmoother,
// whose implementation (an ES module) is loaded on first use.
'use strict';
const wasm = require('../pkg-node/colorsmooth.js');

/** SPEC.md's defaults, from the Rust core. */
const DEFAULT_OPTIONS = Object.freeze(wasm.defaultOptions());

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
}

module.exports = {
  smooth: wasm.smooth,
  uqi: wasm.uqi,
  windowedUqi: wasm.windowedUqi,
  declaredPoints: wasm.declaredPoints,
  parseCloud: wasm.parseCloud,
  parsePly: wasm.parsePly,
  writeCloud: wasm.writeCloud,
  writePly: wasm.writeCloud,
  plyFromCloud: wasm.plyFromCloud,
  addNoise: wasm.addNoise,
  makeScene: wasm.makeScene,
  entropyMap: wasm.entropyMap,
  scenes: wasm.scenes,
  Smoother: wasm.Smoother,
  CloudFile: wasm.CloudFile,
  PlyCloud: wasm.CloudFile,
  ColorInput: wasm.ColorInput,
  latticeSlabs: wasm.latticeSlabs,
  DEFAULT_OPTIONS,
  ColorSmoother,
};
