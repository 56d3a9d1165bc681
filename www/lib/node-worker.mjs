// The Node worker_threads worker of ColorSmoother: owns one wasm instance.
import { createRequire } from 'node:module';
import { parentPort } from 'node:worker_threads';
import { serveSmoothing } from './worker-core.js';

const wasm = createRequire(import.meta.url)('../pkg-node/colorsmooth.js');
parentPort.on('message', (message) => serveSmoothing(message, wasm, (m, transfer) => parentPort.postMessage(m, transfer)));
