// The packed tarball, installed into a fresh folder: used from an ESM script,
// a CJS script, and a browser page with no bundler.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, before, test } from 'node:test';
import { serve } from '../../scripts/serve.mjs';
import { launch } from './browser.mjs';
import * as cs from '../../www/lib/node.mjs';
import { richPly, root, sha256 } from './helpers.mjs';
import { cliLevels, expectedLinearBytes, geometryOf } from './three-helpers.mjs';

let dir;
let app;

before(() => {
  dir = mkdtempSync(join(tmpdir(), 'colorsmooth-pack-'));
  // The test script has just built the package; pack it as it is.
  const [info] = JSON.parse(
    execFileSync('npm', ['pack', '--ignore-scripts', '--json', '--pack-destination', dir], { cwd: fileURLToPath(root), encoding: 'utf8' }),
  );
  const files = info.files.map((f) => f.path);
  for (const needed of ['www/lib/index.js', 'www/lib/node.mjs', 'www/lib/node.cjs', 'www/lib/index.d.ts', 'www/pkg/colorsmooth_bg.wasm', 'www/pkg-node/colorsmooth_bg.wasm']) {
    assert.ok(files.includes(needed), `the tarball holds ${needed}`);
  }
  assert.ok(!files.some((f) => f.startsWith('src/') || f.startsWith('target/')), 'no sources or build trees in the tarball');
  app = join(dir, 'app');
  mkdirSync(app);
  writeFileSync(join(app, 'package.json'), JSON.stringify({ name: 'app', private: true }));
  // three as a user's app has it: the same release the repository tests with (from the npm cache
  // when it is there; a fresh machine's cache holds only the lockfile's tarballs, not three's
  // registry entry, so the registry is asked then).
  const three = JSON.parse(readFileSync(new URL('node_modules/three/package.json', root), 'utf8')).version;
  execFileSync('npm', ['install', join(dir, info.filename), `three@${three}`, '--no-audit', '--no-fund', '--prefer-offline'], { cwd: app });
});

after(() => rmSync(dir, { recursive: true, force: true }));

const expected = () => {
  const s = cs.makeScene('office', 120, 90, 0, { noise: { kind: 'gaussian', sigma: 10 } });
  return sha256(cs.smooth(s.positions, s.colors, { filter: 'bilateral', method: 'batch', radius: 0.05 }).colors);
};

const script = (importLine) => `${importLine}
const s = makeScene('office', 120, 90, 0, { noise: { kind: 'gaussian', sigma: 10 } });
const options = { filter: 'bilateral', method: 'batch', radius: 0.05 };
const direct = smooth(s.positions, s.colors, options);
const pool = new ColorSmoother({ workers: 2 });
pool.smooth(s.positions, s.colors, options).then(async (r) => {
  await pool.terminate();
  const hash = (a) => require('node:crypto').createHash('sha256').update(a).digest('hex');
  console.log(JSON.stringify({ direct: hash(direct.colors), pool: hash(r.colors), radius: DEFAULT_OPTIONS.radius }));
});`;

test('ESM import from the installed package', () => {
  writeFileSync(join(app, 'esm.mjs'), script("import { createRequire } from 'node:module'; const require = createRequire(import.meta.url);\nimport { makeScene, smooth, ColorSmoother, DEFAULT_OPTIONS } from 'colorsmooth';"));
  const out = JSON.parse(execFileSync('node', ['esm.mjs'], { cwd: app, encoding: 'utf8' }));
  assert.deepEqual(out, { direct: expected(), pool: expected(), radius: 0.03 });
});

test('CJS require from the installed package', () => {
  writeFileSync(join(app, 'cjs.cjs'), script("const { makeScene, smooth, ColorSmoother, DEFAULT_OPTIONS } = require('colorsmooth');"));
  const out = JSON.parse(execFileSync('node', ['cjs.cjs'], { cwd: app, encoding: 'utf8' }));
  assert.deepEqual(out, { direct: expected(), pool: expected(), radius: 0.03 });
});

test('the installed package smooths a file within a memory budget, ESM and CJS: the CLI\'s bytes', () => {
  const laz = fileURLToPath(new URL('tests/fixtures/lidar/pdal-laszip-generated.laz', root));
  const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
  const native = join(app, 'native.laz');
  execFileSync(cli, ['smooth', laz, native, '--radius', '150', '--memory', '64MiB', '--tile-size', '400']);
  const call = (out) => `smoothFileWithinBudget(${JSON.stringify(laz)}, ${JSON.stringify(join(app, out))}, { radius: 150 }, { memory: 64 << 20, tileSize: 400 })`;
  writeFileSync(join(app, 'budget.mjs'), `import { smoothFileWithinBudget } from 'colorsmooth';\nconsole.log(${call('esm.laz')}.tiles);`);
  writeFileSync(join(app, 'budget.cjs'), `const { smoothFileWithinBudget } = require('colorsmooth');\nconsole.log(${call('cjs.laz')}.tiles);`);
  for (const [script, out] of [['budget.mjs', 'esm.laz'], ['budget.cjs', 'cjs.laz']]) {
    const tiles = Number(execFileSync('node', [script], { cwd: app, encoding: 'utf8' }));
    assert.ok(tiles > 1, `${script}: ${tiles} tiles`);
    assert.ok(readFileSync(join(app, out)).equals(readFileSync(native)), `${script}: the CLI's bytes`);
  }
});

test('the installed package reads a COPC region by its nodes, ESM and CJS: the CLI\'s --region bytes', () => {
  const copc = fileURLToPath(new URL('tests/fixtures/lidar/pdal-1.2-with-color.copc.laz', root));
  const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
  const box = [636000, 849000, 400, 637500, 851000, 600];
  const native = join(app, 'region.laz');
  execFileSync(cli, ['smooth', copc, native, '--radius', '150', '--region', box.join(',')]);
  const body = (out) => `const reader = await openCopc(${JSON.stringify(copc)});
const region = await reader.smoothRegion(${JSON.stringify(box)}, { radius: 150 }, { laz: true });
writeFileSync(${JSON.stringify(join(app, out))}, region.laz);
console.log(region.nodesRead, reader.nodes.length);`;
  writeFileSync(join(app, 'copc.mjs'), `import { writeFileSync } from 'node:fs';\nimport { openCopc } from 'colorsmooth';\n${body('esm-region.laz')}`);
  writeFileSync(join(app, 'copc.cjs'), `const { writeFileSync } = require('node:fs');\nconst { openCopc } = require('colorsmooth');\n(async () => {\n${body('cjs-region.laz')}\n})();`);
  for (const [script, out] of [['copc.mjs', 'esm-region.laz'], ['copc.cjs', 'cjs-region.laz']]) {
    const [read, nodes] = execFileSync('node', [script], { cwd: app, encoding: 'utf8' }).trim().split(' ').map(Number);
    assert.ok(read < nodes, `${script}: ${read} of ${nodes} nodes`);
    assert.ok(readFileSync(join(app, out)).equals(readFileSync(native)), `${script}: the CLI's bytes`);
  }
});

test('a page with no bundler imports the installed package and smooths', async () => {
  writeFileSync(join(app, 'index.html'), `<!doctype html><meta charset="utf-8">
<script type="importmap">{ "imports": { "colorsmooth": "./node_modules/colorsmooth/www/lib/index.js" } }</script>
<script type="module">
  import { makeScene, smooth, uqi, ColorSmoother } from 'colorsmooth';
  const s = makeScene('office', 120, 90, 0, { noise: { kind: 'gaussian', sigma: 10 } });
  const options = { filter: 'bilateral', method: 'batch', radius: 0.05 };
  const direct = smooth(s.positions, s.colors, options);
  const pool = new ColorSmoother({ workers: 2 });
  const r = await pool.smooth(s.positions, s.colors, options);
  const hex = async (a) => Array.from(new Uint8Array(await crypto.subtle.digest('SHA-256', a)), (b) => b.toString(16).padStart(2, '0')).join('');
  window.result = { direct: await hex(direct.colors), pool: await hex(r.colors), workers: r.stats.workers,
                    better: uqi(s.cleanColors, r.colors, s.positions).uqi > uqi(s.cleanColors, s.colors, s.positions).uqi };
</script>`);
  const server = await serve(app);
  const browser = await launch();
  try {
    const page = await browser.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(server.url);
    await page.waitForFunction(() => window.result, null, { timeout: 30000 });
    const result = await page.evaluate(() => window.result);
    assert.deepEqual(errors, []);
    assert.deepEqual(result, { direct: expected(), pool: expected(), workers: 2, better: true });
  } finally {
    await browser.close();
    await server.close();
  }
});

test("a three.js app: PLYLoader's Uint8 and Float32 linear geometries smoothed through the installed package equal the CLI", () => {
  const bytes = richPly(cs, 'binary_little_endian', 'uchar');
  writeFileSync(join(app, 'scan.ply'), bytes);
  writeFileSync(join(app, 'three.mjs'), `import { readFileSync } from 'node:fs';
import { createHash } from 'node:crypto';
import * as THREE from 'three';
import { PLYLoader } from 'three/addons/loaders/PLYLoader.js';
import { ColorSmoother, parseCloud, smooth } from 'colorsmooth';
console.error = () => {}; // PLYLoader warns about the frame's NaN holes
const file = readFileSync('scan.ply');
const geometry = new PLYLoader().parse(file.buffer.slice(file.byteOffset, file.byteOffset + file.length));
const positions = geometry.getAttribute('position').array;
const color = geometry.getAttribute('color');
const options = { filter: 'bilateral', radius: 0.08 };
const pool = new ColorSmoother({ workers: 2 });
const r = await pool.smooth(positions, color, options);
// Float32 linear colors made from the file's 8-bit sRGB, and back to sRGB by three.js.
const c = new THREE.Color();
const levels = parseCloud(file).colors;
const linear = new THREE.Float32BufferAttribute(Float32Array.from(levels, (l) => c.setRGB(l / 255, 0, 0, THREE.SRGBColorSpace).r), 3);
const f = await pool.smooth(positions, linear, options);
const srgb = Uint8Array.from(f.colors, (v) => Math.round(Math.min(Math.max(c.setRGB(v, v, v).getRGB({}, THREE.SRGBColorSpace).r, 0), 1) * 255));
pool.terminate();
const hash = (a) => createHash('sha256').update(a).digest('hex');
console.log(JSON.stringify({ type: r.colors.constructor.name, pool: hash(r.colors), direct: hash(smooth(positions, color, options).colors),
  float: f.colors.constructor.name, floatBack: hash(srgb) }));
`);
  const out = JSON.parse(execFileSync('node', ['three.mjs'], { cwd: app, encoding: 'utf8' }));
  const geometry = geometryOf(bytes);
  const options = { filter: 'bilateral', radius: 0.08 };
  const want = sha256(expectedLinearBytes(geometry.getAttribute('position').array, geometry.getAttribute('color').array, options, dir));
  const cli = sha256(cliLevels(bytes, options, dir));
  assert.deepEqual(out, { type: 'Uint8Array', pool: want, direct: want, float: 'Float32Array', floatBack: cli });
});

test('TypeScript finds the types through import and through require', () => {
  writeFileSync(join(app, 'esm.mts'), `import { smooth, smoothOwn, storedValues, openCopc, ColorSmoother, type SmoothResult, type StoredRun, type BudgetReport, type CopcRegion } from 'colorsmooth';
const r: SmoothResult = smooth(new Float32Array(3), new Uint8Array(3), { filter: 'mean' }, { colorSpace: 'srgb-linear' });
const pending: Promise<SmoothResult> = new ColorSmoother({ workers: 1 }).smooth(new Float32Array(3), new Float32Array(3), {}, { outputFloat: true });
const stored: Promise<StoredRun> = new ColorSmoother().smoothFile(new Blob([]), { radius: 0.5 }, { memory: 2 ** 30 }, { onPlanned: (p) => p.plannedTempBytes });
const report: Promise<BudgetReport> = new ColorSmoother().smoothFile('in.laz', 'out.laz', {}, { memory: 2 ** 30, tempDir: '/tmp' });
// @ts-expect-error: not a filter
smooth(new Float32Array(3), new Uint8Array(3), { filter: 'blur' });
const region: Promise<CopcRegion> = openCopc('scan.copc.laz').then((c) => c.smoothRegion([0, 0, 0, 1, 1, 1], { radius: 1 }, { colorConvention: 'x257' }));
const own: Uint8Array = smoothOwn(new Float32Array(6), new Uint8Array(6), 1, { filter: 'lattice' }).colors;
// @ts-expect-error: not a color convention
storedValues(new Uint8Array(3), new Uint16Array(3), '12-bit');
export { r, pending, stored, report, region, own };
`);
  writeFileSync(join(app, 'cjs.cts'), `import colorsmooth = require('colorsmooth');
const r: colorsmooth.SmoothResult = colorsmooth.smooth(new Float32Array(3), new Uint8Array(3));
// @ts-expect-error: not a color space
colorsmooth.smooth(new Float32Array(3), new Uint8Array(3), {}, { colorSpace: 'linear' });
export = r;
`);
  writeFileSync(join(app, 'tsconfig.json'), JSON.stringify({
    compilerOptions: { module: 'node16', moduleResolution: 'node16', strict: true, noEmit: true, types: [], lib: ['es2022', 'dom'] },
    files: ['esm.mts', 'cjs.cts'],
  }));
  const tsc = fileURLToPath(new URL('node_modules/typescript/bin/tsc', root));
  execFileSync('node', [tsc, '-p', app], { encoding: 'utf8' });
  // And the compiler does read them: a wrong type is an error.
  writeFileSync(join(app, 'wrong.mts'), "import { smooth } from 'colorsmooth';\nconst n: number = smooth(new Float32Array(3), new Uint8Array(3));\n");
  writeFileSync(join(app, 'tsconfig.json'), JSON.stringify({
    compilerOptions: { module: 'node16', moduleResolution: 'node16', strict: true, noEmit: true, types: [], lib: ['es2022', 'dom'] },
    files: ['wrong.mts'],
  }));
  assert.throws(() => execFileSync('node', [tsc, '-p', app], { encoding: 'utf8' }), (e) => /TS2322/.test(e.stdout));
});
