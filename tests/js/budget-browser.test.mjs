// Files of any size in the browser (SPEC §10): smoothBlobWithinBudget reads
// a Blob by slices in a worker, keeps its buckets and results in one
// private file system file and writes its output there — the native CLI's
// `smooth --memory` bytes for a real LAZ, a real COPC, a binary PLY and a
// Kinect PCD, each in many tiles; Cancel mid-run and remove() leave the
// private file system empty; a closed tab's run folder is removed, a live
// one's kept.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { copyFileSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, before, test } from 'node:test';
import { serve } from '../../scripts/serve.mjs';
import { launch } from './browser.mjs';
import { cliFlags, root, sha256, streamedCases } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
const fixture = (name) => fileURLToPath(new URL(`tests/fixtures/${name}`, root));
const dir = mkdtempSync(join(tmpdir(), 'colorsmooth-budget-browser-'));
let server;
let browser;
let page;
before(async () => {
  server = await serve(fileURLToPath(new URL('../../www/', import.meta.url)));
  browser = await launch();
  page = await browser.newPage();
  await page.goto(`${server.url}examples/three.html`.replace('examples/three.html', ''));
});
after(async () => {
  await browser?.close();
  await server?.close();
  rmSync(dir, { recursive: true, force: true });
});


/** The run folders the private file system of `tab`'s origin holds. */
const runFolders = (tab) => tab.evaluate(async () => {
  const runs = await (await navigator.storage.getDirectory()).getDirectoryHandle('colorsmooth', { create: true });
  const names = [];
  for await (const n of runs.keys()) names.push(n);
  return names;
});

/** Runs smoothBlobWithinBudget in the page on `bytes`: the output's SHA-256, the report, what the private file system holds after remove(). */
const inPage = (bytes, name, options, budget) => page.evaluate(async ([bytes, name, options, budget]) => {
  const cs = await import('/lib/index.js');
  const blob = new File([new Uint8Array(bytes)], name);
  const passes = new Set();
  const { report, file, remove } = await cs.smoothBlobWithinBudget(blob, options, budget, { onProgress: ({ pass }) => passes.add(pass) });
  const digest = new Uint8Array(await crypto.subtle.digest('SHA-256', await file.arrayBuffer()));
  await remove();
  const runs = await (await navigator.storage.getDirectory()).getDirectoryHandle('colorsmooth', { create: true });
  const left = [];
  for await (const entry of runs.keys()) left.push(entry);
  return { sha: Array.from(digest, (b) => b.toString(16).padStart(2, '0')).join(''), report, passes: [...passes], left };
}, [Array.from(bytes), name, options, budget]);

test('a Blob smoothed within a budget in the browser gives the CLI\'s --memory bytes, with 1 to 3 tile workers', { timeout: 180000 }, async () => {
  const cases = streamedCases(cli, dir);
  for (const [k, [input, tileSize, options]] of cases.entries()) {
    const native = join(dir, `native-${k}`);
    execFileSync(cli, ['smooth', input, native, ...cliFlags(options), '--memory', '64MiB', '--tile-size', String(tileSize)]);
    // Tiles smoothed at once finish out of order; they are taken in order.
    // (The budget holds the tile workers too; the tile size, not the
    // budget, decides the bytes.)
    const workers = 1 + (k % 3);
    const got = await inPage(readFileSync(input), input.split('/').at(-1), options, { memory: 128 << 20, tileSize, workers });
    assert.ok(got.report.tiles > workers, `case ${k}: ${got.report.tiles} tiles`);
    assert.ok(got.report.plannedTempBytes >= got.report.tempBytes, `case ${k}: the planned storage bounds the used`);
    assert.equal(got.sha, sha256(readFileSync(native)), `case ${k}: the CLI's bytes`);
    assert.ok(got.passes.includes('writing'), `case ${k}: ${got.passes}`);
    // A LAZ (and a COPC, by its nodes) is decoded over two workers or more first.
    assert.equal(got.passes.includes('decoding'), input.endsWith('.laz') && workers > 1, `case ${k}: ${got.passes}`);
    assert.deepEqual(got.left, [], `case ${k}: remove() leaves the private file system empty`);
  }
});

test('ColorSmoother.smoothFile runs its workers\' count of tiles at once: the CLI\'s --memory bytes', { timeout: 60000 }, async () => {
  const [input, tileSize, options] = streamedCases(cli, dir)[2];
  const native = join(dir, 'native-smoother');
  execFileSync(cli, ['smooth', input, native, ...cliFlags(options), '--memory', '64MiB', '--tile-size', String(tileSize)]);
  const got = await page.evaluate(async ([bytes, options, tileSize]) => {
    const cs = await import('/lib/index.js');
    const smoother = new cs.ColorSmoother({ workers: 3 });
    let planned;
    const { report, file, remove } = await smoother.smoothFile(new File([new Uint8Array(bytes)], 'scene.ply'), options, { memory: 128 << 20, tileSize, sample: 4000 }, { onPlanned: (plan) => { planned = plan; } });
    const output = new Uint8Array(await file.arrayBuffer());
    const digest = new Uint8Array(await crypto.subtle.digest('SHA-256', output));
    await remove();
    // The viewer's sample, read back through the whole-file reader: the
    // input's points and colors before, the output's after.
    const [whole, smoothed] = [cs.parseCloud(new Uint8Array(bytes)), cs.parseCloud(output)];
    const valid = cs.validPoints(whole.positions);
    const { sample } = report;
    const wrong = [];
    sample.indices.forEach((index, k) => {
      const same = (a, b, width) => Array.from({ length: width }, (_, j) => a[width * index + j] === b[width * k + j]).every(Boolean);
      if (!valid[index] || !same(whole.positions, sample.positions, 3) || !same(whole.colors, sample.before, 3) || !same(smoothed.colors, sample.after, 3)) wrong.push(index);
    });
    const changed = sample.indices.filter((index, k) => [0, 1, 2].some((j) => sample.after[3 * k + j] !== sample.before[3 * k + j])).length;
    return {
      sha: Array.from(digest, (b) => b.toString(16).padStart(2, '0')).join(''), tiles: report.tiles, planned: planned.plannedBytes, reported: report.plannedBytes,
      drawn: sample.indices.length, of: sample.points, valid: valid.reduce((n, v) => n + v, 0), wrong, changed,
      plannedSample: [planned.sample.indices.length, planned.sample.after], samePlanned: planned.sample.before.every((v, k) => v === sample.before[k]),
    };
  }, [Array.from(readFileSync(input)), options, tileSize]);
  assert.equal(got.sha, sha256(readFileSync(native)));
  assert.ok(got.tiles > 3, `${got.tiles} tiles`);
  assert.equal(got.planned, got.reported, 'the plan shown before the passes is the run\'s');
  assert.equal(got.of, 160 * 120);
  const expected = (4000 * got.valid) / got.of;
  assert.ok(Math.abs(got.drawn - expected) < 0.1 * expected, `${got.drawn} drawn of ${got.valid} valid`);
  assert.deepEqual(got.wrong, [], 'each drawn point is the file\'s, before and after');
  assert.ok(got.changed > got.drawn / 2, `${got.changed} of ${got.drawn} changed`);
  assert.deepEqual(got.plannedSample, [got.drawn, null], 'the plan carries the sample before the run');
  assert.ok(got.samePlanned);
});

test('Cancel mid-run leaves nothing; a closed tab\'s run folder is removed, a live one\'s kept', { timeout: 120000 }, async () => {
  const frame = join(dir, 'frame.ply');
  execFileSync(cli, ['scene', frame, '--width', '320', '--height', '240']);
  const result = await page.evaluate(async (bytes) => {
    const cs = await import('/lib/index.js');
    const blob = new File([new Uint8Array(bytes)], 'frame.ply');
    const stop = new AbortController();
    let error;
    try {
      await cs.smoothBlobWithinBudget(blob, { method: 'variation', radius: 0.03 }, { memory: 64 << 20, tileSize: 0.2 },
        { signal: stop.signal, onProgress: ({ pass }) => pass === 'smoothing' && stop.abort() });
    } catch (e) {
      error = e.name;
    }
    const runs = await (await navigator.storage.getDirectory()).getDirectoryHandle('colorsmooth', { create: true });
    const list = async () => { const names = []; for await (const n of runs.keys()) names.push(n); return names.sort(); };
    const afterCancel = await list();
    // A folder no lock holds (a closed tab's) and one a live run holds.
    await runs.getDirectoryHandle('run-closed-tab', { create: true });
    await runs.getDirectoryHandle('run-live-tab', { create: true });
    let release;
    await new Promise((acquired) => navigator.locks.request('colorsmooth:run-live-tab', () => { acquired(); return new Promise((r) => { release = r; }); }));
    const removed = await cs.removeLeftoverRuns();
    const kept = await list();
    release();
    await navigator.locks.request('colorsmooth:run-live-tab', () => {}); // released: the tab "closed"
    await cs.removeLeftoverRuns();
    return { error, afterCancel, removed, kept, end: await list() };
  }, Array.from(readFileSync(frame)));
  assert.deepEqual(result, { error: 'AbortError', afterCancel: [], removed: ['run-closed-tab'], kept: ['run-live-tab'], end: [] });
});

test('the page streams a file above its limit within the memory budget: the CLI\'s --memory bytes, downloaded from browser storage, then cleared', { timeout: 120000 }, async () => {
  const demo = await browser.newPage({ acceptDownloads: true });
  const errors = [];
  demo.on('pageerror', (e) => errors.push(e.message));
  await demo.goto(`${server.url}?maxPoints=1000`);
  await demo.waitForSelector('body[data-ready=true]');
  const laz = fixture('lidar/pdal-laszip-generated.laz');
  await demo.setInputFiles('#file-input', laz);
  await demo.waitForFunction(() => /to stream it/.test(document.getElementById('message').textContent));
  assert.match(await demo.textContent('#cloud-info'), /^pdal-laszip-generated\.laz: 1,065 points, .* streamed/);
  await demo.selectOption('#filter', 'gaussian');
  await demo.fill('#radius', '150');
  await demo.fill('#memory', '64');
  // Every text the progress line and the run info show during the runs.
  await demo.evaluate(() => {
    window.shown = [];
    const observer = new MutationObserver(() => {
      for (const id of ['progress-text', 'run-info']) window.shown.push(document.getElementById(id).textContent);
    });
    for (const id of ['progress-text', 'run-info']) observer.observe(document.getElementById(id), { childList: true, characterData: true, subtree: true });
  });
  const runs = await demo.getAttribute('#run-info', 'data-runs');
  await demo.click('#run');
  await demo.waitForFunction((b) => document.getElementById('run-info').dataset.runs !== (b ?? undefined), runs, { timeout: 60000 });
  assert.match(await demo.textContent('#run-info'), /smoothed [\d,]+ of 1,065 valid points in \d+ tiles .* planned peak .* within 64\.0 MiB/);
  // The scan's sample is drawn, before and after (all 1,065 fit the budget's share).
  assert.match(await demo.textContent('#cloud-info'), /^pdal-laszip-generated\.laz: 1,065 points, .* streamed; drawn: 1,065 of them, a uniform random sample/);
  assert.equal(await demo.isHidden('#gl'), false);
  assert.deepEqual(await demo.$$eval('#views button', (bs) => bs.map((b) => [b.dataset.view, b.getAttribute('aria-selected')])),
    [['input', 'false'], ['result', 'true'], ['difference', 'false']]);
  assert.doesNotMatch(await demo.textContent('#run-info'), /next to nothing to average/, 'r = 150 finds neighbours');
  const [download] = await Promise.all([demo.waitForEvent('download'), demo.click('#download')]);
  assert.equal(download.suggestedFilename(), 'pdal-laszip-generated-gaussian-original.laz');
  const native = join(dir, 'page-native.laz');
  execFileSync(cli, ['smooth', laz, native, '--filter', 'gaussian', '--radius', '150', '--memory', '64MiB']);
  assert.equal(sha256(readFileSync(await download.path())), sha256(readFileSync(native)), 'the CLI\'s --memory bytes');
  // Save as…: the picker (here a private file system file stands in for the
  // one a user picks; headless Chromium closes the real one) gets the bytes.
  assert.equal(await demo.isVisible('#save-as'), true, 'Chromium has the save picker');
  await demo.evaluate(() => {
    window.showSaveFilePicker = async ({ suggestedName }) => (await navigator.storage.getDirectory()).getFileHandle(`picked-${suggestedName}`, { create: true });
  });
  await demo.click('#save-as');
  await demo.waitForFunction(() => /^Saved picked-/.test(document.getElementById('message').textContent));
  const saved = await demo.evaluate(async () => {
    const root = await navigator.storage.getDirectory();
    const name = 'picked-pdal-laszip-generated-gaussian-original.laz';
    const bytes = new Uint8Array(await (await (await root.getFileHandle(name)).getFile()).arrayBuffer());
    await root.removeEntry(name);
    return Array.from(new Uint8Array(await crypto.subtle.digest('SHA-256', bytes)), (b) => b.toString(16).padStart(2, '0')).join('');
  });
  assert.equal(saved, sha256(readFileSync(native)), 'the picked file holds the CLI\'s bytes');
  assert.match(await demo.textContent('#storage-info'), /the stored output: /);
  // At the default Kinect-scale radius a lidar point is alone: the page says so.
  await demo.fill('#radius', '0.03');
  await demo.click('#run');
  await demo.waitForFunction(() => document.getElementById('run-info').dataset.runs === '2', null, { timeout: 60000 });
  assert.match(await demo.textContent('#run-info'), /At r = 0\.03 a neighbourhood holds 1\.00 points on average, itself included: there is next to nothing to average/);
  assert.match(await demo.textContent('#run-info'), /about r = [\d.]+ gives a point ten neighbours, by the scan's density grid/);
  const shown = await demo.evaluate(() => window.shown);
  const seen = (pattern) => assert.ok(shown.some((t) => pattern.test(t)), `${pattern} among ${JSON.stringify([...new Set(shown)])}`);
  seen(/^Planned: 1,065 points in tiles of side [\d.]+, 2 smoothed at once \(a worker each\), planned peak [\d.]+ MiB within 64\.0 MiB, temporary storage [\d.]+ KiB\.$/);
  seen(/^Planned: .* At r = 0\.03 a point has about [\d.]+ points within reach, itself included \(the scan's estimate\): there is next to nothing to average; Cancel and raise the radius \(about r = [\d.]+ gives/);
  seen(/^smoothing: 1,065 \/ 1,065 points, tile \d+ of \d+ — /);
  seen(/^writing: 1,065 \/ 1,065 points, [\d.]+ KiB written — /);
  await demo.click('#clear-stored');
  await demo.waitForFunction(() => !/the stored output/.test(document.getElementById('storage-info').textContent));
  const left = await runFolders(demo);
  assert.deepEqual(left, [], 'Clear stored empties the private file system');
  assert.deepEqual(errors, []);
  await demo.close();
});

test('a run the browser storage cannot hold is refused before its buckets, with both figures, and leaves nothing', { timeout: 60000 }, async () => {
  const demo = await browser.newPage();
  // A quota of 1 MiB, all used: what a full disk leaves.
  await demo.addInitScript(() => {
    navigator.storage.estimate = async () => ({ usage: 2 ** 20, quota: 2 ** 20 });
  });
  await demo.goto(`${server.url}?maxPoints=1000`);
  await demo.waitForSelector('body[data-ready=true]');
  await demo.setInputFiles('#file-input', fixture('lidar/pdal-laszip-generated.laz'));
  await demo.waitForFunction(() => /to stream it/.test(document.getElementById('message').textContent));
  await demo.fill('#radius', '150');
  await demo.click('#run');
  await demo.waitForFunction(() => /browser storage/.test(document.getElementById('message').textContent), null, { timeout: 30000 });
  assert.match(await demo.textContent('#message'),
    /pdal-laszip-generated\.laz needs about [\d.]+ KiB of browser storage \(temporary files [\d.]+ KiB, the output about 17\.8 KiB\); 4\.2 KiB of the quota's 1\.0 MiB is free/);
  const left = await runFolders(demo);
  assert.deepEqual(left, [], 'nothing is left in the private file system');
  await demo.close();
});

test('a file that changes after it was picked is named, not a hang', { timeout: 60000 }, async () => {
  const demo = await browser.newPage();
  await demo.goto(`${server.url}?maxPoints=1000`);
  await demo.waitForSelector('body[data-ready=true]');
  const path = join(dir, 'changing.laz');
  copyFileSync(fixture('lidar/pdal-laszip-generated.laz'), path);
  await demo.setInputFiles('#file-input', path);
  await demo.waitForFunction(() => /to stream it/.test(document.getElementById('message').textContent));
  // The file is rewritten (a longer one) after it was picked.
  writeFileSync(path, Buffer.concat([readFileSync(path), Buffer.alloc(1000)]));
  await demo.fill('#radius', '150');
  await demo.click('#run');
  await demo.waitForFunction(() => /no longer be read/.test(document.getElementById('message').textContent), null, { timeout: 30000 });
  assert.match(await demo.textContent('#message'), /^changing\.laz: it can no longer be read \(at byte \d+\): the file changed or went away since it was picked; pick it again$/);
  await demo.close();
});

test('a streamed run scored against a reference file: the page\'s UQI and MSE are the CLI\'s uqi over every point', { timeout: 90000 }, async () => {
  const [clean, noisy] = [join(dir, 'clean.ply'), join(dir, 'noisy.ply')];
  execFileSync(cli, ['scene', clean, '--width', '120', '--height', '90', '--depth-noise']);
  execFileSync(cli, ['noise', clean, noisy, '--kind', 'gaussian', '--sigma', '15']);
  const demo = await browser.newPage({ acceptDownloads: true });
  await demo.goto(`${server.url}?maxPoints=1000`);
  await demo.waitForSelector('body[data-ready=true]');
  await demo.setInputFiles('#file-input', noisy);
  await demo.waitForFunction(() => /to stream it/.test(document.getElementById('message').textContent));
  await demo.setInputFiles('#reference-input', clean);
  await demo.waitForFunction(() => /^Reference: clean\.ply/.test(document.getElementById('message').textContent));
  await demo.selectOption('#filter', 'bilateral');
  await demo.fill('#radius', '0.05');
  await demo.fill('#memory', '64');
  await demo.click('#run');
  await demo.waitForFunction(() => document.getElementById('run-info').dataset.runs === '1', null, { timeout: 60000 });
  const shown = await demo.evaluate(() => Object.fromEntries(['uqi-input', 'uqi-result', 'mse-input', 'mse-result']
    .map((id) => document.getElementById(id)).map((e) => [e.id, { value: e.dataset.value, text: e.textContent }])));
  const [download] = await Promise.all([demo.waitForEvent('download'), demo.click('#download')]);
  const out = join(dir, 'scored.ply');
  copyFileSync(await download.path(), out);
  // The whole-file metric of the CLI, on the files themselves.
  const uqi = (other) => JSON.parse(execFileSync(cli, ['uqi', clean, other, '--json'], { encoding: 'utf8' }));
  for (const [which, file] of [['input', noisy], ['result', out]]) {
    const q = uqi(file);
    assert.ok(Math.abs(Number(shown[`uqi-${which}`].value) - q.uqi) < 1e-9, `${which}: ${JSON.stringify(shown)} against ${q.uqi}`);
    assert.equal(shown[`mse-${which}`].text, q.mse.toFixed(3), which);
  }
  assert.ok(Number(shown['uqi-result'].value) > Number(shown['uqi-input'].value));
  assert.match(await demo.getAttribute('#metrics', 'title'), /^against clean\.ply, over all [\d,]+ points valid in both$/);
  await demo.close();
});
