// The main thread's side of the file worker: one request, one promise. A
// worker that dies (out of memory on a huge file) fails what it was doing
// with a message, and the next request starts a new one.

export class CloudFiles {
  constructor() {
    this._worker = null;
    this._pending = new Map();
    this._next = 0;
  }

  _spawn() {
    const worker = new Worker(new URL('./file-worker.js', import.meta.url), { type: 'module' });
    worker.onmessage = ({ data }) => {
      const request = this._pending.get(data.id);
      this._pending.delete(data.id);
      if (data.ok) request?.resolve(data);
      else request?.reject(new Error(data.message));
    };
    worker.onerror = (e) => {
      e.preventDefault?.();
      this._fail(new Error(`the file worker failed: ${e.message || 'it stopped (out of memory?)'}`));
    };
    return worker;
  }

  _fail(error) {
    this._worker?.terminate();
    this._worker = null;
    for (const request of this._pending.values()) request.reject(error);
    this._pending.clear();
  }

  /** Sends `{ type, ...payload }`; resolves the worker's reply. */
  request(type, payload, transfer = []) {
    this._worker ??= this._spawn();
    const id = ++this._next;
    return new Promise((resolve, reject) => {
      this._pending.set(id, { resolve, reject });
      this._worker.postMessage({ type, id, ...payload }, transfer);
    });
  }
}
