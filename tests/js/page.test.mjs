// The demo page end to end in headless chromium: the sample, noise, every
// method (UQI equal to the native CLI's), a dropped PLY with extras smoothed
// and downloaded byte for byte as the CLI writes it, a broken file, headers
// with counts no page could hold (streamed, and refused by the run), cancel
// and run again, and the README's
// screenshot.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, before, test } from 'node:test';
import * as cs from '../../www/lib/node.mjs';
import { openDemoPage } from './browser.mjs';
import { richPly, root } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
let demo;
let page;
let dir;
const errors = [];

before(async () => {
  dir = mkdtempSync(join(tmpdir(), 'colorsmooth-page-'));
  demo = await openDemoPage({ width: 1400, height: 860 }, (p) => p.on('pageerror', (e) => errors.push(e.message)));
  page = demo.page;
});

after(async () => {
  await demo?.close();
  rmSync(dir, { recursive: true, force: true });
});

async function setOptions(o) {
  for (const [id, value] of Object.entries(o)) {
    const tag = await page.$eval(`#${id}`, (e) => e.tagName);
    if (tag === 'SELECT') await page.selectOption(`#${id}`, String(value));
    else await page.fill(`#${id}`, String(value));
  }
}

async function runAndWait() {
  const before = await page.getAttribute('#run-info', 'data-runs');
  await page.click('#run');
  await page.waitForFunction((b) => document.getElementById('run-info').dataset.runs !== (b ?? undefined), before, { timeout: 60000 });
}

function cliArgs(o) {
  const args = ['--filter', o.filter, '--method', o.method, '--radius', String(o.radius)];
  if (o.threshold !== undefined) args.push('--threshold', String(o.threshold));
  if (o.sigmaC !== undefined) args.push('--sigma-c', String(o.sigmaC));
  return args;
}

/** UQI of `out` against `clean`, by the CLI (the windowed one with `key` = 'uqi_windowed'). */
const cliUqi = (clean, out, key = 'uqi') => JSON.parse(execFileSync(cli, ['uqi', clean, out, '--json', '--windowed'], { encoding: 'utf8' }))[key];

/**
 * The 160×120 kinect sample with Gaussian noise σ = 10 (seed 1) on the page,
 * and the same clean and noisy clouds written by the CLI.
 */
async function noisyKinectSample() {
  await page.selectOption('#sample-name', 'kinect');
  await page.selectOption('#sample-size', '160x120');
  await page.click('#load-sample');
  await setOptions({ 'noise-kind': 'gaussian', 'noise-amount': 10, 'noise-seed': 1 });
  await page.click('#add-noise');
  const clean = join(dir, 'clean.ply');
  const noisy = join(dir, 'noisy.ply');
  execFileSync(cli, ['scene', clean, '--name', 'kinect', '--width', '160', '--height', '120']);
  execFileSync(cli, ['noise', clean, noisy, '--kind', 'gaussian', '--sigma', '10', '--seed', '1']);
  return { clean, noisy };
}

test('sample, noise, every method: the UQI shown equals the native CLI', async () => {
  const { clean, noisy } = await noisyKinectSample();
  const inputUqi = cliUqi(clean, noisy);
  assert.equal(Number(await page.getAttribute('#uqi-input', 'data-value')), inputUqi);
  assert.equal(Number(await page.getAttribute('#uqiw-input', 'data-value')), cliUqi(clean, noisy, 'uqi_windowed'));
  for (const method of ['original', 'discrimination', 'variation', 'batch']) {
    const o = { filter: 'bilateral', method, radius: 0.05, threshold: 5, sigmaC: 10 };
    await setOptions(o);
    await runAndWait();
    const out = join(dir, `${method}.ply`);
    execFileSync(cli, ['smooth', noisy, out, ...cliArgs(o)]);
    assert.equal(Number(await page.getAttribute('#uqi-result', 'data-value')), cliUqi(clean, out), method);
    assert.equal(Number(await page.getAttribute('#uqiw-result', 'data-value')), cliUqi(clean, out, 'uqi_windowed'), method);
    // The views a result brings.
    const views = await page.$$eval('#views button', (bs) => bs.map((b) => b.dataset.view));
    assert.deepEqual(views, ['input', 'result', 'reference', 'difference', ...(method === 'original' ? [] : ['entropy']), 'mask', 'radius']);
  }
  for (const view of ['entropy', 'mask', 'difference', 'radius']) {
    await page.click(`button[data-view=${view}]`);
    assert.equal(await page.isVisible('#legend'), true, view);
  }
  await page.check('#flat');
  await page.click('button[data-view=result]');
  assert.equal(await page.isVisible('#flat-canvas'), true);
  await page.uncheck('#flat');
});

async function dropFile(name, bytes, selector = 'main') {
  await page.evaluate(
    ({ name, data, selector }) => {
      const file = new File([Uint8Array.from(atob(data), (c) => c.charCodeAt(0))], name);
      const transfer = new DataTransfer();
      transfer.items.add(file);
      const target = document.querySelector(selector);
      target.dispatchEvent(new DragEvent('dragenter', { bubbles: true, dataTransfer: transfer }));
      target.dispatchEvent(new DragEvent('drop', { bubbles: true, dataTransfer: transfer }));
    },
    { name, data: Buffer.from(bytes).toString('base64'), selector },
  );
}

test('a dropped PLY with extras and faces comes back byte for byte as the CLI writes it', async () => {
  const input = richPly(cs, 'binary_little_endian', 'uchar');
  await dropFile('rich.ply', input);
  await page.waitForFunction(() => document.getElementById('cloud-info').textContent.startsWith('rich.ply'));
  assert.match(await page.textContent('#cloud-info'), /3,072 points.*organized 64×48.*2 face/);
  const o = { filter: 'median', method: 'batch', radius: 0.08, threshold: 4.5 };
  await setOptions({ ...o, seed: 3 });
  await runAndWait();
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download')]);
  const got = join(dir, 'downloaded.ply');
  await download.saveAs(got);
  const inPath = join(dir, 'rich.ply');
  const want = join(dir, 'rich-cli.ply');
  writeFileSync(inPath, input);
  execFileSync(cli, ['smooth', inPath, want, ...cliArgs(o), '--seed', '3']);
  assert.deepEqual(readFileSync(got), readFileSync(want));
  // A reference dropped on its box must match point for point.
  await dropFile('other.ply', tinyPly(), '#reference-drop');
  await page.waitForFunction(() => /point for point/.test(document.getElementById('message').textContent));
});

/** A valid 3-point PLY. */
function tinyPly() {
  const ply = cs.plyFromCloud(new Float32Array(9), new Uint8Array(9));
  return cs.writePly(ply, new Uint8Array(9));
}

test('a broken file shows a clear message and the page stays usable', async () => {
  const good = richPly(cs, 'binary_little_endian', 'uchar');
  await dropFile('broken.ply', good.subarray(0, good.length - 40));
  await page.waitForFunction(() => /broken\.ply: PLY body truncated/.test(document.getElementById('message').textContent));
  assert.equal(await page.isVisible('#message'), true);
  await dropFile('notply.ply', new TextEncoder().encode('hello world'));
  await page.waitForFunction(() => /notply\.ply: not a point cloud file colorsmooth reads/.test(document.getElementById('message').textContent));
  // Still usable: the previous cloud is still loaded and runs.
  assert.match(await page.textContent('#cloud-info'), /^rich\.ply/);
  await setOptions({ filter: 'mean', method: 'original', radius: 0.05 });
  await runAndWait();
  assert.match(await page.textContent('#run-info'), /mean \/ original/);
  // Bad parameters are named too.
  await setOptions({ radius: -1 });
  await page.click('#run');
  await page.waitForFunction(() => /radius = -1/.test(document.getElementById('message').textContent));
});

test('a lidar file at the default radius is named as finding no neighbours, with a radius that would', async () => {
  await page.setInputFiles('#file-input', fileURLToPath(new URL('tests/fixtures/lidar/pdal-1.2-with-color.copc.laz', root)));
  await page.waitForFunction(() => document.getElementById('cloud-info').textContent.startsWith('pdal-1.2-with-color.copc.laz'));
  await setOptions({ filter: 'bilateral', method: 'original', radius: 0.03 });
  await runAndWait();
  // The CLI proposes the same radius (crates/colorsmooth-cli/tests/cli.rs).
  assert.match(await page.textContent('#run-info'), /a neighbourhood holds 1\.00 points on average, itself included: .* \(about r = 215\.85 gives a point ten neighbours/);
});

test('headers whose counts no page could hold are refused with what is wrong', async () => {
  const text = (t) => new TextEncoder().encode(t);
  // More vertices than a 32-bit wasm build addresses (the CLI then finds the body short).
  await dropFile('trillion.ply', text('ply\nformat ascii 1.0\nelement vertex 999999999999\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n'));
  await page.waitForFunction(() => /trillion\.ply: PLY header line 3: element count "999999999999" is more than this build can address/.test(document.getElementById('message').textContent));
  // A PCD whose POINTS overflows 32 bits.
  const pcd = '# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 4294967295\nHEIGHT 4294967295\nPOINTS 18446744065119617025\nDATA ascii\n1 2 3 4\n';
  await dropFile('overflow.pcd', text(pcd));
  await page.waitForFunction(() => /overflow\.pcd: PCD header line 9: "18446744065119617025" is more than this build can address/.test(document.getElementById('message').textContent));
  // A LAS header declaring 2^32 − 1 points in a 487-byte file: refused from its header.
  const las = new Uint8Array(487);
  const view = new DataView(las.buffer);
  las.set(text('LASF'), 0);
  las[24] = 1; las[25] = 2; las[104] = 2;
  view.setUint16(94, 227, true); view.setUint32(96, 227, true);
  view.setUint16(105, 26, true); view.setUint32(107, 0xffffffff, true);
  for (let k = 0; k < 3; k++) view.setFloat64(131 + 8 * k, 0.01, true);
  // More points than the page draws: opened to stream, and the run refuses its body by name.
  await dropFile('billions.las', las);
  await page.waitForFunction(() => /^billions\.las: 4,294,967,295 points, .* streamed/.test(document.getElementById('cloud-info').textContent));
  await setOptions({ radius: 0.05 });
  await runAndWait();
  assert.match(await page.textContent('#message'), /the points are truncated at byte offset 487: the header declares 4294967295 of 26 bytes from offset 227/);
});

/** `promise`, or an error naming `step` if it has not settled in `ms`: a hang says where it is. */
async function within(step, promise, ms = 60000) {
  let timer;
  const late = new Promise((_, fail) => {
    timer = setTimeout(() => fail(new Error(`${step}: not done after ${ms / 1000} s`)), ms);
  });
  try {
    return await Promise.race([promise, late]);
  } finally {
    clearTimeout(timer);
  }
}

test('corrupt LAZ files fail with the reader\'s message; a file worker that traps is restarted; the page goes on', { timeout: 180000 }, async () => {
  const openAndRun = async () => {
    await dropFile('rich.ply', richPly(cs, 'binary_little_endian', 'uchar'));
    await page.waitForFunction(() => document.getElementById('cloud-info').textContent.startsWith('rich.ply'));
    await setOptions({ filter: 'mean', method: 'original', radius: 0.05 });
    await runAndWait();
  };
  // The two LAZ streams on which the laz crate panicked and recursed without end are error values now.
  await within('opening and running rich.ply', openAndRun());
  for (const [name, message] of [
    ['laz_decoder_panics_on_corrupt_stream', 'corrupt arithmetic-coded stream'],
    ['laz_gps_time_recursion_overflows_the_stack', 'corrupt gps time'],
  ]) {
    await within(`dropping ${name}`, dropFile(`${name}.laz`, readFileSync(new URL(`fuzz/regressions/cloud_file/${name}`, root))));
    await page.waitForFunction(([n, m]) => document.getElementById('message').textContent.startsWith(`${n}.laz: LAS file: LAZ chunk 0 (points 0 to 575): IoError: ${m}`), [name, message]);
  }
  const [kept] = await within('the first download', Promise.all([page.waitForEvent('download'), page.click('#download')]));
  assert.equal(kept.suggestedFilename(), 'rich-mean-original.ply', 'the open cloud is still held');
  // A trap in the file worker (a stack overflow, injected into its parse for files named trap*) is reported
  // and the worker replaced. Routing turns the HTTP cache off, so the restarted worker is injected too.
  await page.route('**/file-worker.js', async (route) => {
    const real = await (await route.fetch()).text();
    const parse = 'cloud = parseCloud(';
    assert.ok(real.includes(parse), 'the file worker parses where the fault is injected');
    const overflow = 'const overflow = (n) => overflow(n + 1) + 1;\n';
    const body = overflow + real.replace(parse, `cloud = file.name.startsWith('trap') ? overflow(0) : parseCloud(`);
    await route.fulfill({ contentType: 'text/javascript', body });
  });
  await within('reloading with the injected worker', page.reload());
  await page.waitForSelector('body[data-ready=true]', { timeout: 30000 });
  await within('opening and running rich.ply after the reload', openAndRun());
  await within('dropping trap.laz', dropFile('trap.laz', Buffer.from('LASF')));
  await page.waitForFunction(() => document.getElementById('message').textContent.startsWith('trap.laz: the decoder failed on corrupt data (Maximum call stack size exceeded); the file worker was restarted'));
  // The restarted file worker no longer holds rich.ply: the download says so; opened again, it works.
  assert.match(await within('reading the cloud info', page.textContent('#cloud-info')), /^rich\.ply/);
  // Download is asynchronous (the output is made, then saved): its message comes after the click.
  await within('clicking download with no cloud held', page.click('#download'));
  await page.waitForFunction(() => /no longer held for the download.*open it again/.test(document.getElementById('message').textContent));
  await within('opening and running rich.ply in the restarted worker', openAndRun());
  const [download] = await within('the last download', Promise.all([page.waitForEvent('download'), page.click('#download')]));
  assert.equal(download.suggestedFilename(), 'rich-mean-original.ply');
  await page.unroute('**/file-worker.js');
});

test('dropped LAS, LAZ, COPC and PCD files come back in their own format as the CLI writes them', async () => {
  // Ours (laspy's 16-bit LAZ, PCL's PCD), and real files of PDAL's test data: an 8-bit LAS (libLAS),
  // a COPC (PDAL's writers.copc), PDAL's PCD with F 8 positions and U 2 colors.
  const files = [
    ['las/scan_1_4_format8.laz', 'LAS laz', 0.05],
    ['pcl/frame_binary_compressed.pcd', 'PCD binary_compressed', 0.05],
    ['lidar/pdal-1.2-with-color.las', 'LAS las', 150],
    ['lidar/pdal-1.2-with-color.copc.laz', 'LAS laz \\(COPC\\)', 150],
    ['lidar/pdal-autzen-utm.pcd', 'PCD binary', 150],
  ];
  for (const [name, container, radius] of files) {
    const input = readFileSync(new URL(`tests/fixtures/${name}`, root));
    const base = name.split('/')[1];
    await dropFile(base, input);
    await page.waitForFunction((b) => document.getElementById('cloud-info').textContent.startsWith(b), base);
    assert.match(await page.textContent('#cloud-info'), new RegExp(container));
    const o = { filter: 'bilateral', method: 'original', radius, sigmaC: 25 };
    await setOptions(o);
    await runAndWait();
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download')]);
    assert.equal(download.suggestedFilename(), base.replace(/((\.copc)?\.\w+)$/, '-bilateral-original$1'));
    const got = join(dir, `downloaded-${base}`);
    await download.saveAs(got);
    const inPath = join(dir, base);
    const want = join(dir, `cli-${base}`);
    writeFileSync(inPath, input);
    execFileSync(cli, ['smooth', inPath, want, ...cliArgs(o)]);
    assert.ok(readFileSync(got).equals(readFileSync(want)), `${base}: the page's download equals the CLI's output`);
    assert.ok(!readFileSync(got).equals(input), `${base}: colors changed`);
    if (base.endsWith('.copc.laz')) {
      // laspy's CopcReader finds every point, whole cube and node by node.
      execFileSync('python3', [fileURLToPath(new URL('scripts/check_copc.py', root)), inPath, got]);
    }
  }
});

test('cancel a long run, then run again', async () => {
  await page.selectOption('#sample-size', '640x480');
  await page.click('#load-sample');
  await setOptions({ filter: 'median', method: 'variation', radius: 0.11, workers: 2 });
  await page.click('#run');
  await page.waitForFunction(() => document.getElementById('progress').value > 0, null, { timeout: 30000 });
  await page.click('#cancel');
  await page.waitForFunction(() => document.getElementById('progress-text').textContent === 'Cancelled.');
  assert.equal(await page.isEnabled('#run'), true);
  await setOptions({ filter: 'gaussian', method: 'original', radius: 0.02 });
  await runAndWait();
  assert.match(await page.textContent('#run-info'), /gaussian \/ original.*with 2 workers/);
});

test('a huge radius on a 640×480 frame is refused up front, naming the budget field', async () => {
  await page.selectOption('#sample-size', '640x480');
  await page.click('#load-sample');
  await setOptions({ filter: 'mean', method: 'original', radius: 3, workers: 2 });
  const started = Date.now();
  await runAndWait();
  const message = await page.textContent('#message');
  assert.match(message, /above the work budget maxPairs = 4\.00e9: use a smaller radius, or raise maxPairs/);
  console.log(`# refused in ${Date.now() - started} ms`);
  // Raising the field is how to ask for it anyway; a small radius runs.
  await setOptions({ radius: 0.01, maxPairs: 4e9 });
  await runAndWait();
  assert.match(await page.textContent('#run-info'), /mean \/ original, r = 0\.01/);
});

test('the lattice filter runs in the page and equals the native CLI', async () => {
  const { clean, noisy } = await noisyKinectSample();
  const o = { filter: 'lattice', method: 'variation', radius: 0.11, sigmaC: 10, threshold: 5 };
  await setOptions({ ...o, workers: 2 });
  assert.equal(await page.inputValue('#range'), 'rgb', 'choosing the lattice picks its range');
  await runAndWait();
  const out = join(dir, 'lattice.ply');
  execFileSync(cli, ['smooth', noisy, out, ...cliArgs(o)]);
  assert.equal(Number(await page.getAttribute('#uqi-result', 'data-value')), cliUqi(clean, out));
  await setOptions({ filter: 'bilateral' });
  assert.equal(await page.inputValue('#range'), 'rgb');
});

test('a smoothing worker that crashes or fails to load shows an error; the next run starts new workers', async () => {
  await page.selectOption('#sample-size', '160x120');
  await page.click('#load-sample');
  await setOptions({ filter: 'gaussian', method: 'original', radius: 0.03 });
  // New pools (a new worker count each time) fetch worker.js again, here replaced.
  const failures = [
    ['throws', { contentType: 'text/javascript', body: "self.onmessage = () => { throw new Error('test: the worker crashed'); };" }, /the worker crashed/],
    ['runs out of memory', {
      contentType: 'text/javascript',
      body: 'self.onmessage = () => { const m = new WebAssembly.Memory({ initial: 1, maximum: 65536 }); for (;;) m.grow(4096); };',
    }, /colorsmooth worker failed/],
    ['does not load', { status: 500, body: 'no worker here' }, /colorsmooth worker failed: .*worker\.js did not load/],
  ];
  let workers = 3;
  for (const [what, response, message] of failures) {
    await page.route('**/lib/worker.js', (route) => route.fulfill(response));
    await setOptions({ workers: workers++ });
    await runAndWait();
    assert.equal(await page.textContent('#progress-text'), 'Failed.', what);
    const shown = await page.textContent('#message');
    assert.match(shown, message, what);
    console.log(`# a worker that ${what}: ${shown}`);
    await page.unroute('**/lib/worker.js');
    await runAndWait();
    assert.match(await page.textContent('#run-info'), /gaussian \/ original, r = 0\.03: smoothed/, `${what}: the next run works`);
    assert.equal(await page.textContent('#message'), '', what);
  }
  // A second Run while one is in flight is refused: the button is off until the run ends.
  await page.selectOption('#sample-size', '640x480');
  await page.click('#load-sample');
  await setOptions({ filter: 'median', method: 'variation', radius: 0.11 });
  await page.click('#run');
  assert.equal(await page.isEnabled('#run'), false);
  await page.click('#cancel');
  await page.waitForFunction(() => document.getElementById('progress-text').textContent === 'Cancelled.');
});

test('screenshot for the README', async () => {
  await page.selectOption('#sample-name', 'office');
  await page.click('#load-sample');
  await setOptions({ 'noise-kind': 'gaussian', 'noise-amount': 15, 'noise-seed': 1 });
  await page.click('#add-noise');
  await setOptions({ filter: 'bilateral', method: 'discrimination', radius: 0.03, sigmaC: 20, threshold: 5.5 });
  await runAndWait();
  await page.click('button[data-view=mask]');
  await page.check('#compare');
  await page.waitForTimeout(300);
  // Into the README only when asked (UPDATE_SCREENSHOTS=1): tests leave tracked files alone.
  const images = process.env.UPDATE_SCREENSHOTS ? fileURLToPath(new URL('docs/images/', root)) : dir;
  mkdirSync(images, { recursive: true });
  await page.screenshot({ path: join(images, 'demo-page.png') });
  assert.deepEqual(errors, [], 'no uncaught errors on the page');
});
