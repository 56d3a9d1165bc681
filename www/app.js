// The demo page: load a cloud (a sample, or a dropped PLY, LAS/LAZ/COPC or PCD file), add noise, smooth it
// in Web Workers through the package's ColorSmoother, look at it in 3D or as an
// image, read UQI against the reference, download the result.
import { bytesText } from './lib/budget.js';
import { ColorSmoother, DEFAULT_NOISE, addNoise, defaultSigmaS, makeScene, optionTable, radiusForNeighbours, rangesFor, removeLeftoverRuns, scenes, smoothBlobWithinBudget, storageUse, uqi, validPoints, windowedUqi } from './lib/index.js';
import { CloudFiles } from './cloud-files.js';
import { Viewer } from './viewer.js';
import { difference, drawLegend, maskColors, scalarColors } from './colormap.js';

const $ = (id) => document.getElementById(id);
const state = { cloud: null, reference: null, referenceName: '', result: null, view: 'input', controller: null, smoother: null, streamed: null, stored: null, streamedReference: null, scores: null };
let viewer = null;
/** Reads and writes cloud files in a worker, and keeps the open one for the download. */
const files = new CloudFiles();
// A restarted file worker has lost the open file: the download needs it again.
files.onRestart = () => {
  if (state.cloud) state.cloud.fileLost = true;
};

/**
 * The largest cloud the page takes: 20 million points opened, smoothed with
 * 2 workers and downloaded in headless chromium at a peak of 6.1 GB in the
 * tab (about 300 bytes a point over the page, its file worker and two
 * smoothing workers; docs/reliability.md). Bigger clouds are refused from
 * their header; the CLI takes any size (`--memory` streams LAS/LAZ/COPC,
 * binary PLY and binary PCD in tiles within a budget: docs/scale.md).
 */
const MAX_POINTS = Number(new URLSearchParams(location.search).get('maxPoints')) || 20_000_000;
/** Files over 2 GiB cannot be held: a browser's ArrayBuffer is no bigger. */
const MAX_FILE_BYTES = 2 ** 31;
/**
 * A file above either limit is streamed instead (LAS, LAZ, COPC, binary PLY
 * or binary PCD): smoothed in tiles within the memory budget (#memory) in a
 * worker, its temporary files and output in the browser's private file
 * system — the bytes of `colorsmooth smooth IN OUT --memory` (lib/budget.js).
 * `?maxPoints=N` lowers the limit (how the tests reach this path).
 */
const MIB = 2 ** 20;

/** The default memory budget: a quarter of the device's memory (navigator.deviceMemory, in GiB), 256 MiB to 4 GiB. */
function defaultMemoryMiB() {
  const device = navigator.deviceMemory;
  return device ? Math.min(4096, Math.max(256, Math.round((device * 1024) / 4 / 64) * 64)) : 2048;
}


async function showStorage() {
  try {
    const { usage, quota } = await storageUse();
    $('storage-info').textContent = `Browser storage: ${bytesText(usage)} used of ${bytesText(quota)}` + (state.stored ? ` (the stored output: ${bytesText(state.stored.file.size)})` : '') + '.';
  } catch {
    $('storage-info').textContent = '';
  }
}

function showMessage(text, kind = 'error') {
  const box = $('message');
  box.textContent = text;
  box.className = kind === 'error' ? '' : 'ok';
  box.hidden = !text;
}

function fmt(v, digits = 6) {
  if (v === Infinity) return '∞';
  return Number.isFinite(v) ? v.toFixed(digits) : '–';
}

// ---------------------------------------------------------------- loading

function setCloud(cloud, reference, referenceName) {
  state.cloud = cloud;
  state.streamed = null;
  state.reference = reference;
  state.referenceName = referenceName;
  state.result = null;
  state.view = 'input';
  viewer?.setCloud(cloud.positions);
  $('flat').disabled = !cloud.width;
  if (!cloud.width) $('flat').checked = false;
  setSavable(false);
  const valid = countValid(cloud.positions);
  $('cloud-info').textContent = `${cloud.name}: ${cloud.n.toLocaleString()} point${cloud.n === 1 ? '' : 's'} (${valid.toLocaleString()} valid)` +
    (cloud.width ? `, organized ${cloud.width}×${cloud.height}` : '') + `, ${cloud.file.container} ${cloud.file.format}${cloud.file.copc ? ' (COPC)' : ''}` +
    (cloud.extras ? `; also ${cloud.extras}` : '');
  refresh();
}

function countValid(p) {
  return validPoints(p).reduce((n, v) => n + v, 0);
}

async function loadSample() {
  const name = $('sample-name').value;
  const [w, h] = $('sample-size').value.split('x').map(Number);
  const scene = makeScene(name, w, h, 0);
  try {
    const file = await files.request('adopt', { positions: scene.positions.slice(), colors: scene.cleanColors.slice(), width: w, height: h });
    setCloud({ name: `sample "${name}"`, fileName: `${name}-${w}x${h}`, positions: scene.positions, colors: scene.cleanColors, width: w, height: h, n: w * h, file },
      scene.cleanColors, 'the clean scene');
    showMessage(`Loaded the ${name} sample with its clean colors as the reference. Add noise, then Run.`, 'ok');
  } catch (e) {
    showMessage(e.message);
  }
}

/** The file name's extension for a cloud file's container and encoding. */
function extensionOf(file) {
  if (file.copc) return '.copc.laz';
  return file.container === 'LAS' ? `.${file.format}` : `.${file.container.toLowerCase()}`;
}

/** A file too large to hold: Run streams it, and its scan gives a sample to draw. */
function openStreamed(file, declared) {
  state.cloud = null;
  state.result = null;
  state.reference = null;
  state.streamedReference = null;
  state.scores = null;
  state.streamed = file;
  $('gl').hidden = true;
  $('flat-canvas').hidden = true;
  setSavable(false);
  $('flat').disabled = true;
  const points = declared === null ? '' : `${declared.toLocaleString()} points, `;
  $('cloud-info').textContent = `${file.name}: ${points}${bytesText(file.size)} — more than this page holds (${MAX_POINTS.toLocaleString()} points, 2 GiB): ` +
    'Run smooths it in tiles within the memory budget, streamed through the browser\'s private file system; its scan draws a sample of it.';
  refresh();
  showMessage(`Opened ${file.name} to stream it. Set the memory budget, then Run.`, 'ok');
}

/** The points a streamed run keeps to draw: at most a million, and at most 1/512 of the budget's bytes (about 60 bytes each while held). */
const sampleFor = (memory) => Math.min(1_000_000, Math.floor(memory / 512));

/** Draws a streamed file's sample (taken by its scan): the views hold it in place of the cloud. */
function showStreamedSample(file, sample) {
  const n = sample.before.length / 3;
  state.cloud = { name: file.name, positions: sample.positions, colors: sample.before, width: 0, height: 0, n, sampledFrom: sample.points };
  state.result = null;
  state.view = 'input';
  $('gl').hidden = false;
  viewer?.setCloud(sample.positions);
  $('cloud-info').textContent = `${file.name}: ${sample.points.toLocaleString()} points, ${bytesText(file.size)}, streamed; drawn: ${n.toLocaleString()} of them, ` +
    'a uniform random sample of its valid points taken by the scan (scores are over every point).';
  refresh();
}

async function openFile(file, asReference) {
  if (asReference && state.streamed) {
    // Read beside the run, like the file it scores: any size.
    state.streamedReference = file;
    state.referenceName = file.name;
    state.scores = null;
    refresh();
    return showMessage(`Reference: ${file.name}. Run scores the input and the result against it over every point.`, 'ok');
  }
  if (asReference && !state.cloud) return showMessage('Open a cloud before its reference.');
  showMessage(`Reading ${file.name} (${(file.size / 1e6).toFixed(1)} MB)…`, 'ok');
  try {
    const { declared } = await files.request('declared', { file });
    if (file.size > MAX_FILE_BYTES || declared > MAX_POINTS) {
      if (asReference) throw new Error(`${file.name} is larger than this page holds, so it cannot be a reference here.`);
      return openStreamed(file, declared);
    }
    const read = await files.request('open', { file, maxPoints: MAX_POINTS, reference: asReference });
    if (asReference) {
      if (read.length !== state.cloud.n) throw new Error(`${file.name} has ${read.length} points but the cloud has ${state.cloud.n}: a reference must match point for point.`);
      state.reference = read.colors;
      state.referenceName = file.name;
      refresh();
      showMessage(`Reference: ${file.name}.`, 'ok');
      return;
    }
    const extras = read.elements.flatMap((e) => (e.name === 'vertex' || e.name === 'points' ? [] : [`${e.count.toLocaleString()} ${e.name}`])).join(', ');
    setCloud({ name: file.name, fileName: file.name.replace(/(\.copc)?\.(ply|las|laz|pcd)$/i, ''), positions: read.positions, colors: read.colors,
      width: read.width, height: read.height, n: read.length, file: read, extras }, null, '');
    $('cloud-info').dataset.fileWorkerBytes = read.memoryBytes;
    showMessage(`Opened ${file.name}.`, 'ok');
  } catch (e) {
    showMessage(e.message);
  }
}

// ---------------------------------------------------------------- noise and smoothing

/** The parameter the noise field sets, per kind. */
const NOISE_AMOUNT = { gaussian: 'sigma', 'salt-pepper': 'rho', vignetting: 'a' };

function noise() {
  const c = state.cloud;
  if (!c) return showMessage('Load a cloud first.');
  if (state.streamed) return showMessage('Noise is added to a cloud the page holds; a streamed file is smoothed as it is.');
  const kind = $('noise-kind').value;
  const amount = Number($('noise-amount').value);
  const key = NOISE_AMOUNT[kind];
  try {
    const colors = addNoise(c.positions, c.colors, { kind, [key]: amount, seed: Number($('noise-seed').value), width: c.width, height: c.height });
    state.reference = c.colors;
    state.referenceName = 'the cloud before noise';
    c.colors = colors;
    state.result = null;
    state.view = 'input';
    setSavable(false);
    refresh();
    showMessage(`Added ${kind} noise (${key} = ${amount}).`, 'ok');
  } catch (e) {
    showMessage(e.message);
  }
}

/** The core's smoothing options, a control each (id: the option's JS name). */
const SMOOTH_OPTIONS = optionTable();

/** A labelled control per smoothing option, before the workers' control. */
function buildOptionControls() {
  const workers = $('workers').closest('label');
  for (const option of SMOOTH_OPTIONS) {
    const label = document.createElement('label');
    label.title = `${option.help} (${option.range}; ${option.flag} on the command line)`;
    label.append(`${option.name} `);
    let control;
    if (option.kind === 'name') {
      control = document.createElement('select');
      for (const choice of option.choices) control.append(new Option(choice, choice));
    } else {
      control = document.createElement('input');
      control.type = 'number';
      control.min = '0';
      control.step = option.kind === 'integer' ? '1' : 'any';
    }
    control.id = option.name;
    if (option.default !== null) control.value = option.default;
    label.append(control);
    workers.before(label);
  }
}

/** The options as the controls hold them; an empty number keeps its default. */
function options() {
  const o = {};
  for (const option of SMOOTH_OPTIONS) {
    const value = $(option.name).value;
    if (option.kind === 'name') o[option.name] = value;
    else if (value.trim() !== '') o[option.name] = Number(value);
  }
  return o;
}

/** Least time between two progress repaints during a run. */
const PROGRESS_EVERY_MS = 250;

/** Run on a file too large to hold: smoothBlobWithinBudget, its output kept in the private file system. */
async function runStreamed() {
  const file = state.streamed;
  const memory = Math.floor(Number($('memory').value)) * MIB;
  if (!(memory >= 64 * MIB)) return showMessage('The memory budget must be at least 64 MiB.');
  await clearStored();
  const workers = Math.max(1, Math.floor(Number($('workers').value)) || 1);
  const { controller, started, o } = beginRun();
  let plan;
  try {
    state.scores = null;
    const { report, file: out, remove } = await smoothBlobWithinBudget(file, o, { memory, workers, sample: sampleFor(memory) }, {
      signal: controller.signal,
      reference: state.streamedReference ?? undefined,
      onPlanned: (p) => {
        plan = p;
        if (p.sample) showStreamedSample(file, p.sample);
        // Before the passes: a radius that finds about no neighbours is flagged while the run can still be cancelled.
        const few = p.estimatedNeighbours !== null && p.estimatedNeighbours < 2
          ? ` At r = ${o.radius} a point has about ${p.estimatedNeighbours.toFixed(2)} points within reach, itself included (the scan's estimate): there is next to nothing to average; Cancel and raise the radius${radiusHint(null, p)}.`
          : '';
        $('run-info').textContent = `Planned: ${p.stats.points.toLocaleString()} points in tiles of side ${+p.tileSize.toPrecision(4)}, ` +
          `${workers} smoothed at once (a worker each), planned peak ${bytesText(p.plannedBytes)} within ${bytesText(memory)}, ` +
          `temporary storage ${bytesText(p.plannedTempBytes)}.${few}`;
      },
      onProgress: ({ pass, done, total, bytesRead, bytesWritten, tilesDone, tilesBucketed }) => {
        $('progress').value = total ? done / total : 0;
        const what = {
          decoding: `${bytesText(bytesRead)} of ${bytesText(file.size)} read, decoded by ${workers} workers`,
          scanning: `${bytesText(bytesRead)} of ${bytesText(file.size)} read`,
          bucketing: `${tilesBucketed.toLocaleString()} tiles bucketed so far`,
          smoothing: `tile ${tilesDone.toLocaleString()} of ${tilesBucketed.toLocaleString()}`,
          writing: `${bytesText(bytesWritten)} written`,
          reference: `the reference ${state.referenceName}`,
        }[pass];
        $('progress-text').textContent = `${pass}: ${done.toLocaleString()}${total ? ` / ${total.toLocaleString()}` : ''} points, ${what} — ${((performance.now() - started) / 1000).toFixed(1)} s`;
      },
    });
    const base = file.name.replace(/(\.copc)?\.(ply|las|laz|pcd)$/i, '');
    const extension = file.name.slice(base.length);
    state.stored = { file: out, remove, name: `${base}-${o.filter}-${o.method}${extension}` };
    const s = report.stats;
    $('progress-text').textContent = `Done: ${s.points.toLocaleString()} points in ${((performance.now() - started) / 1000).toFixed(1)} s.`;
    $('run-info').textContent = `${o.filter} / ${o.method}, r = ${o.radius}: smoothed ${s.smoothed.toLocaleString()} of ${s.valid.toLocaleString()} valid points ` +
      `in ${report.tiles.toLocaleString()} tiles of side ${+report.tileSize.toPrecision(4)} (largest ${report.largestTile.toLocaleString()} points; ${workers} at once), ` +
      `planned peak ${bytesText(report.plannedBytes)} within ${bytesText(memory)}, temporary space ${bytesText(report.scratchBytes)}; the output is stored in the browser until the next run or Clear stored.` +
      (report.quality ? ` Against the input, over all ${report.quality.n.toLocaleString()} valid points: UQI ${report.quality.uqi.toFixed(4)}, MSE ${report.quality.mse.toFixed(2)}, PSNR ${report.quality.psnr.toFixed(2)} dB.` : '') +
      neighbourNote(s, o, null, plan);
    setSavable(true);
    $('clear-stored').disabled = false;
    state.scores = report.againstReference;
    if (report.sample && state.cloud) {
      state.result = { colors: report.sample.after, options: o };
      state.view = 'result';
    }
    refresh();
    showMessage('');
  } catch (e) {
    $('progress-text').textContent = e.name === 'AbortError' ? 'Cancelled.' : 'Failed.';
    showMessage(e.name === 'AbortError' ? 'Cancelled. Nothing is left in the browser\'s storage.' : e.message, e.name === 'AbortError' ? 'ok' : 'error');
  } finally {
    endRun();
    showStorage();
  }
}

/**
 * A note when the radius left the points next to no neighbours (fewer
 * than 2 a neighbourhood on average, itself included: a lidar file at the
 * default Kinect-scale radius), as the CLI notes it; else ''.
 */
function neighbourNote(stats, o, positions, plan) {
  const mean = stats.neighborsVisited / Math.max(1, stats.valid);
  if (o.filter === 'lattice' || stats.valid < 2 || mean >= 2) return '';
  return ` At r = ${o.radius} a neighbourhood holds ${mean.toFixed(2)} points on average, itself included: there is next to nothing to average; raise the radius, in the file's unit${radiusHint(positions, plan)}.`;
}

/** The radius that would give a point about ten neighbours: from the cloud held, or a streamed run's plan (its scan's density grid). */
function radiusHint(positions, plan) {
  if (positions) {
    const proposed = radiusForNeighbours(positions, 10);
    return proposed === null || proposed === undefined ? '' : ` (about r = ${proposed.toFixed(2)} gives a point ten neighbours, were they spread evenly over the cloud's x-y extent)`;
  }
  const proposed = plan?.proposedRadius;
  return proposed === null || proposed === undefined ? '' : ` (about r = ${proposed.toFixed(2)} gives a point ten neighbours, by the scan's density grid)`;
}

/** Marks a run begun: the controls, its controller, its start and options. */
function beginRun() {
  const controller = new AbortController();
  state.controller = controller;
  $('run').disabled = true;
  $('cancel').disabled = false;
  $('progress').value = 0;
  return { controller, started: performance.now(), o: options() };
}

/** Marks a run ended (done, failed or cancelled). */
function endRun() {
  state.controller = null;
  $('run').disabled = false;
  $('cancel').disabled = true;
  // Counts finished runs, for scripts that wait on one.
  $('run-info').dataset.runs = String(Number($('run-info').dataset.runs ?? 0) + 1);
}

/** Removes the stored output of a streamed run, if any. */
async function clearStored() {
  const stored = state.stored;
  state.stored = null;
  $('clear-stored').disabled = true;
  if (state.streamed) setSavable(false);
  await stored?.remove();
  showStorage();
}

async function run() {
  if (state.streamed) return runStreamed();
  const c = state.cloud;
  if (!c) return showMessage('Load a cloud first.');
  const workers = Math.max(1, Math.floor(Number($('workers').value)) || 1);
  if (!state.smoother || state.smoother.workers !== workers) {
    state.smoother?.terminate();
    state.smoother = new ColorSmoother({ workers });
  }
  const { controller, started, o } = beginRun();
  let shownAt = -Infinity;
  try {
    const result = await state.smoother.smooth(c.positions, c.colors, o, {
      signal: controller.signal,
      onProgress: (p) => {
        // A few repaints a second: on a machine with as many workers as
        // cores, every repaint takes time from the workers.
        if (p.done < p.total && p.elapsedMs - shownAt < PROGRESS_EVERY_MS) return;
        shownAt = p.elapsedMs;
        $('progress').value = p.fraction;
        $('progress-text').textContent = `${p.done.toLocaleString()} / ${p.total.toLocaleString()} points — ${(p.elapsedMs / 1000).toFixed(1)} s`;
      },
    });
    result.options = o;
    state.result = result;
    state.view = 'result';
    const s = result.stats;
    $('progress-text').textContent = `Done: ${s.points.toLocaleString()} points in ${((performance.now() - started) / 1000).toFixed(2)} s.`;
    $('run-info').textContent = `${o.filter} / ${o.method}, r = ${o.radius}: smoothed ${s.smoothed.toLocaleString()} of ${s.valid.toLocaleString()} valid points ` +
      `(${((100 * s.smoothed) / Math.max(1, s.valid)).toFixed(1)} %) in ${s.elapsedMs.toFixed(0)} ms with ${s.workers} worker${s.workers > 1 ? 's' : ''}` +
      (s.seeds !== null ? `, ${s.seeds.toLocaleString()} batch seeds` : '') + '.' + neighbourNote(s, o, c.positions);
    $('run-info').dataset.elapsedMs = s.elapsedMs;
    $('run-info').dataset.workerMemoryBytes = s.workerMemoryBytes;
    setSavable(true);
    showMessage('');
    refresh();
  } catch (e) {
    if (e.name === 'AbortError') {
      $('progress-text').textContent = 'Cancelled.';
      showMessage('Cancelled. The workers were stopped; Run starts again.', 'ok');
    } else {
      $('progress-text').textContent = 'Failed.';
      showMessage(e.message);
    }
  } finally {
    endRun();
  }
}

/** Saves a Blob as `name` (a stored output: straight from the private file system). */
function save(blob, name) {
  const link = document.createElement('a');
  link.href = URL.createObjectURL(blob);
  link.download = name;
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(link.href), 10000);
}

/** The output to save: a streamed run's stored output, or the held cloud written with the result in its format; null if none. */
async function outputToSave() {
  if (state.streamed) return state.stored && { blob: state.stored.file, name: state.stored.name };
  const { cloud, result } = state;
  if (!cloud || !result) return null;
  if (cloud.fileLost) throw new Error(`${cloud.name} is no longer held for the download (the file worker restarted): open it again.`);
  const { bytes } = await files.request('write', { colors: result.colors.slice(), smoothed: result.smoothed.slice() });
  return { blob: new Blob([bytes], { type: 'application/octet-stream' }), name: `${cloud.fileName}-${result.options.filter}-${result.options.method}${extensionOf(cloud.file)}` };
}

async function download() {
  try {
    const out = await outputToSave();
    if (out) save(out.blob, out.name);
  } catch (e) {
    showMessage(e.message);
  }
}

/** Writes the output to a file the user picks (where the browser has the picker), streamed from the stored file: never whole in memory. */
async function saveAs() {
  try {
    const out = await outputToSave();
    if (!out) return;
    const handle = await window.showSaveFilePicker({ suggestedName: out.name });
    await out.blob.stream().pipeTo(await handle.createWritable());
    showMessage(`Saved ${handle.name} (${bytesText(out.blob.size)}).`, 'ok');
  } catch (e) {
    // A picker the user closed is no error.
    if (e.name !== 'AbortError') showMessage(e.message);
  }
}

/** Enables or disables saving the output (Download, and Save as… where the browser has the picker). */
function setSavable(ready) {
  $('download').disabled = !ready;
  $('save-as').disabled = !ready;
}

// ---------------------------------------------------------------- views and metrics

const VIEWS = {
  input: { label: 'input', ready: () => true, colors: () => ({ colors: state.cloud.colors }) },
  result: { label: 'result', ready: () => state.result, colors: () => ({ colors: state.result.colors }) },
  reference: { label: 'reference', ready: () => state.reference, colors: () => ({ colors: state.reference }) },
  difference: {
    label: 'difference',
    ready: () => state.result,
    colors: () => {
      const against = state.reference ?? state.cloud.colors;
      const d = difference(state.result.colors, against);
      return { colors: scalarColors(d, 0, 64, 'inferno'), legend: { ramp: 'inferno', min: '0', max: '≥ 64', title: `|result − ${state.reference ? 'reference' : 'input'}|, levels` } };
    },
  },
  entropy: {
    label: 'entropy',
    ready: () => state.result?.entropy && state.result.options.method !== 'original',
    colors: () => ({ colors: scalarColors(state.result.entropy, 0, 8, 'viridis'), legend: { ramp: 'viridis', min: '0', max: '8 bits', title: 'neighbourhood entropy H' } }),
  },
  mask: {
    label: 'smoothed mask',
    ready: () => state.result?.smoothed,
    colors: () => ({ colors: maskColors(state.cloud.colors, state.result.smoothed), legend: null, note: 'red: not smoothed' }),
  },
  radius: {
    label: 'radius',
    ready: () => state.result?.radius,
    colors: () => {
      const r = state.result.radius;
      const max = state.result.options.radius;
      const shown = Float32Array.from(r, (v) => (v > 0 ? v : NaN));
      return { colors: scalarColors(shown, 0, max, 'viridis'), legend: { ramp: 'viridis', min: '0', max: `${max} m`, title: 'radius used (gray: not smoothed)' } };
    },
  },
};

function refresh() {
  const bar = $('views');
  bar.replaceChildren();
  if (!state.cloud) return metrics();
  if (!VIEWS[state.view].ready()) state.view = 'input';
  for (const [key, v] of Object.entries(VIEWS)) {
    if (!v.ready()) continue;
    const b = document.createElement('button');
    b.textContent = v.label;
    b.dataset.view = key;
    b.setAttribute('role', 'tab');
    b.setAttribute('aria-selected', String(key === state.view));
    b.onclick = () => {
      state.view = key;
      refresh();
    };
    bar.append(b);
  }
  draw();
  metrics();
}

function draw() {
  const view = VIEWS[state.view].colors();
  const compare = $('compare').checked && state.view !== 'input';
  const panes = compare ? [state.cloud.colors, view.colors] : [view.colors];
  const legend = $('legend');
  legend.hidden = !view.legend && !view.note;
  if (view.legend) {
    drawLegend($('legend-bar'), view.legend.ramp);
    $('legend-bar').hidden = false;
    $('legend-min').textContent = view.legend.min;
    $('legend-max').textContent = view.legend.max;
    $('legend-title').textContent = view.legend.title;
  } else if (view.note) {
    $('legend-bar').hidden = true;
    $('legend-min').textContent = '';
    $('legend-max').textContent = '';
    $('legend-title').textContent = view.note;
  }
  const flat = $('flat').checked && state.cloud.width;
  $('flat-canvas').hidden = !flat;
  $('gl').hidden = !!flat;
  if (flat) {
    const { width: w, height: h } = state.cloud;
    const canvas = $('flat-canvas');
    canvas.width = w * panes.length;
    canvas.height = h;
    const ctx = canvas.getContext('2d');
    const valid = validPoints(state.cloud.positions);
    panes.forEach((colors, k) => {
      const image = ctx.createImageData(w, h);
      for (let i = 0; i < w * h; i++) {
        image.data[4 * i] = valid[i] ? colors[3 * i] : 21;
        image.data[4 * i + 1] = valid[i] ? colors[3 * i + 1] : 22;
        image.data[4 * i + 2] = valid[i] ? colors[3 * i + 2] : 26;
        image.data[4 * i + 3] = 255;
      }
      ctx.putImageData(image, k * w, 0);
    });
  } else if (viewer) {
    panes.forEach((colors, k) => viewer.setColors(k, colors));
    viewer.setViewports(panes.length);
  }
}

function metrics() {
  const put = (which, q, windowed) => {
    $(`uqi-${which}`).textContent = q ? fmt(q.uqi) : '–';
    $(`uqi-${which}`).dataset.value = q ? String(q.uqi) : '';
    $(`uqiw-${which}`).textContent = windowed ? fmt(windowed.uqi) : '–';
    $(`uqiw-${which}`).dataset.value = windowed ? String(windowed.uqi) : '';
    $(`bands-${which}`).textContent = q ? q.bands.map((b) => fmt(b, 4)).join(', ') : '–';
    $(`mse-${which}`).textContent = q ? fmt(q.mse, 3) : '–';
    $(`psnr-${which}`).textContent = q ? fmt(q.psnr, 3) : '–';
  };
  if (state.streamed) {
    // Over every point, from the streamed passes: never the drawn sample.
    const s = state.scores;
    put('input', s?.input, null);
    put('result', s?.output, null);
    $('metrics').title = s ? `against ${state.referenceName}, over all ${s.output.n.toLocaleString()} points valid in both`
      : 'No scores: open a reference file of the same points before Run (the input is scored against itself in the run info).';
    return;
  }
  if (!state.reference) {
    put('input', null, null);
    put('result', null, null);
    $('metrics').title = 'No reference: load a sample, add noise, or open a reference cloud file.';
    return;
  }
  $('metrics').title = `against ${state.referenceName}`;
  const { positions, width, height } = state.cloud;
  const score = (colors) => {
    if (!colors) return [null, null];
    let windowed = null;
    try {
      if (width) windowed = windowedUqi(state.reference, colors, positions, width, height);
    } catch {
      // An organized cloud without one complete 8×8 window has no windowed UQI: shown as –.
    }
    return [uqi(state.reference, colors, positions), windowed];
  };
  try {
    put('input', ...score(state.cloud.colors));
    put('result', ...score(state.result?.colors));
  } catch (e) {
    showMessage(e.message);
  }
}

// ---------------------------------------------------------------- wiring

function init() {
  for (const s of scenes()) $('sample-name').append(new Option(`${s.name} — ${s.description}`, s.name));
  buildOptionControls();
  $('workers').value = navigator.hardwareConcurrency || 2;
  $('memory').value = defaultMemoryMiB();
  $('clear-stored').onclick = clearStored;
  // What a tab closed mid-run left in the private file system (never a live tab's).
  removeLeftoverRuns().catch(() => []).then(showStorage);
  try {
    viewer = new Viewer($('gl'));
  } catch (e) {
    showMessage(e.message);
  }
  $('load-sample').onclick = loadSample;
  $('file-input').onchange = (e) => e.target.files[0] && openFile(e.target.files[0], false);
  $('reference-input').onchange = (e) => e.target.files[0] && openFile(e.target.files[0], true);
  $('add-noise').onclick = noise;
  const noiseAmount = () => ($('noise-amount').value = DEFAULT_NOISE[NOISE_AMOUNT[$('noise-kind').value]]);
  $('noise-kind').onchange = noiseAmount;
  noiseAmount();
  $('noise-seed').value = DEFAULT_NOISE.seed;
  // Each filter's own ranges and σs default, from the core.
  $('filter').onchange = () => {
    const filter = $('filter').value;
    const ranges = rangesFor(filter);
    if (!ranges.includes($('range').value)) $('range').value = ranges[0];
    const share = defaultSigmaS(filter, 1);
    $('sigmaS').placeholder = share === 1 ? '= radius' : `= radius × ${+share.toFixed(4)}`;
  };
  $('filter').onchange();
  $('run').onclick = run;
  $('cancel').onclick = () => state.controller?.abort();
  $('download').onclick = download;
  $('save-as').hidden = !window.showSaveFilePicker;
  $('save-as').onclick = saveAs;
  $('compare').onchange = () => state.cloud && draw();
  $('flat').onchange = () => state.cloud && draw();
  $('point-size').oninput = (e) => viewer?.setPointSize(Number(e.target.value));
  $('reset-view').onclick = () => viewer?.resetCamera();

  let depth = 0;
  document.addEventListener('dragenter', (e) => {
    e.preventDefault();
    depth++;
    $('drop-hint').hidden = false;
  });
  document.addEventListener('dragleave', () => {
    if (--depth <= 0) $('drop-hint').hidden = true;
  });
  document.addEventListener('dragover', (e) => {
    e.preventDefault();
    $('reference-drop').classList.toggle('over', $('reference-drop').contains(e.target));
  });
  document.addEventListener('drop', (e) => {
    e.preventDefault();
    depth = 0;
    $('drop-hint').hidden = true;
    $('reference-drop').classList.remove('over');
    const file = e.dataTransfer?.files?.[0];
    if (file) openFile(file, $('reference-drop').contains(e.target));
  });
  $('page-limit').textContent = `Up to ${MAX_POINTS.toLocaleString()} points (files up to 2 GiB) are drawn; a larger LAS/LAZ/COPC, binary PLY or binary PCD file is streamed within the memory budget ` +
    `(default ${defaultMemoryMiB()} MiB: a quarter of this device's memory${navigator.deviceMemory ? '' : ', which the browser does not say'}).`;
  loadSample().then(() => (document.body.dataset.ready = 'true'));
}

init();
