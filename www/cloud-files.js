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
      else if (data.restart) this._fail(new Error(data.message), request);
      else request?.reject(new Error(data.message));
    };
    worker.onerror = (e) => {
      e.preventDefault?.();
      this._fail(new Error(`the file worker failed: ${e.message || 'it stopped (out of memory?)'}`));
    };
    return worker;
  }

  /** Ends the worker and what it held: the open file is gone. */
  _fail(error, request) {
    this._worker?.terminate();
    this._worker = null;
    request?.reject(error);
    for (const pending of this._pending.values()) pending.reject(error);
    this._pending.clear();
    this.onRestart?.();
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
