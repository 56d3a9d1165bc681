// A static file server on 127.0.0.1 (a free port unless PORT is set), for the
// demo page and the browser tests; it answers range requests (206), as the
// COPC viewer (www/examples/copc.html) needs. `node scripts/serve.mjs [DIR]` serves DIR
// (default www/) until stopped; `serve(dir)` does the same from a test.
// A /node_modules/… path that DIR does not hold is served from the
// repository's node_modules, for the examples' import maps (three.js from its
// npm package, no bundler).
import { createReadStream, existsSync, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json',
  '.wasm': 'application/wasm',
  '.png': 'image/png',
  '.svg': 'image/svg+xml',
  '.ply': 'application/octet-stream',
  '.las': 'application/octet-stream',
  '.laz': 'application/octet-stream',
  '.pcd': 'application/octet-stream',
};

const NODE_MODULES = fileURLToPath(new URL('../node_modules/', import.meta.url));

export function serve(dir, port = 0) {
  const server = createServer((req, res) => {
    let path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    let base = resolve(dir);
    if (path.startsWith('/node_modules/') && !existsSync(join(base, 'node_modules'))) {
      base = resolve(NODE_MODULES);
      path = path.slice('/node_modules'.length);
    }
    let file = normalize(join(base, path));
    if (file !== base && !file.startsWith(base + sep)) {
      res.writeHead(403).end('forbidden');
      return;
    }
    try {
      if (statSync(file).isDirectory()) file = join(file, 'index.html');
      const { size, mtimeMs } = statSync(file);
      const headers = {
        'Content-Type': TYPES[extname(file)] ?? 'application/octet-stream',
        'Cache-Control': 'no-cache',
        'Accept-Ranges': 'bytes',
        ETag: `"${size}-${Math.floor(mtimeMs)}"`,
      };
      // A range request (the COPC viewer's): 206 with those bytes.
      const range = /^bytes=(\d+)-(\d*)$/.exec(req.headers.range ?? '');
      if (range) {
        const start = Number(range[1]);
        const end = Math.min(range[2] === '' ? size - 1 : Number(range[2]), size - 1);
        if (start > end) {
          res.writeHead(416, { 'Content-Range': `bytes */${size}` }).end();
          return;
        }
        res.writeHead(206, { ...headers, 'Content-Range': `bytes ${start}-${end}/${size}`, 'Content-Length': end - start + 1 });
        createReadStream(file, { start, end }).pipe(res);
        return;
      }
      res.writeHead(200, { ...headers, 'Content-Length': size });
      createReadStream(file).pipe(res);
    } catch {
      res.writeHead(404, { 'Content-Type': 'text/plain' }).end(`not found: ${path}`);
    }
  });
  return new Promise((done, fail) => {
    server.once('error', fail);
    server.listen(port, '127.0.0.1', () => {
      const url = `http://127.0.0.1:${server.address().port}/`;
      done({ url, close: () => new Promise((r) => server.close(r)) });
    });
  });
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const dir = process.argv[2] ?? fileURLToPath(new URL('../www/', import.meta.url));
  const { url } = await serve(dir, Number(process.env.PORT ?? 0));
  console.log(`colorsmooth: serving ${dir} at ${url} (Ctrl-C stops)`);
}
