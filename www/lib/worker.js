// The browser module worker of ColorSmoother: owns one wasm instance.
import init, { Smoother, addStats, memoryBytes } from '../pkg/colorsmooth.js';
import { serveSmoothing } from './worker-core.js';

const ready = init();
self.onmessage = async (event) => {
  try {
    await ready;
  } catch (error) {
    self.postMessage({ type: 'error', job: event.data.job, message: `colorsmooth: the wasm module failed to load: ${error.message}` });
    return;
  }
  serveSmoothing(event.data, { Smoother, addStats, memoryBytes }, (message, transfer) => self.postMessage(message, transfer));
};
