// Types of the colorsmooth package (browser and Node entries alike).

/** `lattice`: the approximate joint position–color Gaussian of SPEC §3.1, linear in the points. */
export type Filter = 'mean' | 'gaussian' | 'bilateral' | 'median' | 'lattice';
export type Method = 'original' | 'discrimination' | 'variation' | 'batch';
/** `none`: the lattice without colors (a Gaussian). Default: band for the bilateral, rgb for the lattice. */
export type ColorRange = 'band' | 'rgb' | 'none';
export type PlyFormat = 'ascii' | 'binary_little_endian' | 'binary_big_endian';
/** Every container's encodings: PLY's three, PCD's ascii | binary | binary_compressed, LAS's las | laz. */
export type CloudFormat = PlyFormat | 'binary' | 'binary_compressed' | 'las' | 'laz';
export type NoiseKind = 'gaussian' | 'salt-pepper' | 'vignetting';
/** SPEC §9: the filters work on sRGB levels; linear values are converted in and out. */
export type ColorSpace = 'srgb' | 'srgb-linear';

/** The parts of a three.js BufferAttribute / InterleavedBufferAttribute colorsmooth reads. */
export interface ColorAttributeLike {
  readonly isBufferAttribute?: true;
  readonly isInterleavedBufferAttribute?: true;
  readonly itemSize: number;
  readonly count: number;
  readonly normalized: boolean;
}

/**
 * Colors as a client holds them, r g b per point: a Uint8Array (levels, or
 * normalized linear values), a Uint16Array (normalized), a Float32Array
 * (0..1), or a three.js color attribute. Typed arrays are read as 'srgb'
 * unless the control says otherwise; three.js attributes as 'srgb-linear'.
 */
export type ColorInputValues = Uint8Array | Uint8ClampedArray | Uint16Array | Float32Array | ColorAttributeLike;

/** How colors are read and handed back. */
export interface ColorControl {
  /** Default: 'srgb' for typed arrays, 'srgb-linear' for three.js attributes. */
  colorSpace?: ColorSpace;
  /** Return Float32 values 0..1 (in the same color space) instead of the input's type. */
  outputFloat?: boolean;
}

/** SPEC.md §3, §5. Every key is optional; DEFAULT_OPTIONS holds the defaults. */
export interface SmoothOptions {
  filter?: Filter;
  method?: Method;
  /** Neighbourhood radius in metres (R_max for variation and batch). */
  radius?: number;
  /** Spatial sigma in metres; null = defaultSigmaS(filter, r) of the radius r each point is smoothed with. */
  sigmaS?: number | null;
  /** Bilateral range sigma, levels on 0..255. */
  sigmaC?: number;
  /** The bilateral's or the lattice's color distance: one of rangesFor(filter). */
  range?: ColorRange;
  /** Entropy threshold in bits, 0..8. */
  threshold?: number;
  /** Batch visiting order seed (number or BigInt). */
  seed?: number | bigint;
  /** Work budget (SPEC §9): a run estimated to visit more neighbour pairs is refused before it starts. */
  maxPairs?: number | bigint;
}

export interface SmoothStats {
  points: number;
  valid: number;
  smoothed: number;
  /** Batch only: seed points of the visiting walk; null otherwise. */
  seeds: number | null;
  neighborsVisited: number;
  /** The neighbour pairs the run was estimated to visit before it started. */
  estimatedPairs: number;
  indexMs: number;
  filterMs: number;
}

export interface SmoothResult<C = Uint8Array | Uint16Array | Float32Array> {
  /** New colors, r g b per point, in the input's representation and color space. */
  colors: C;
  /** 1 where the filter was applied. */
  smoothed: Uint8Array;
  /** Radius used per point (0 when not smoothed). */
  radius: Float32Array;
  /** Entropy per point where the method computed one, NaN elsewhere. */
  entropy: Float32Array;
  stats: SmoothStats;
}

export interface Quality {
  uqi: number;
  /** Q of red, green, blue. */
  bands: [number, number, number];
  mse: number;
  /** Infinity when MSE is 0. */
  psnr: number;
  n: number;
}

export interface WindowedQuality {
  uqi: number;
  /** Mean Q of red, green, blue over the windows. */
  bands: [number, number, number];
  /** Complete 8×8 windows. */
  windows: number;
}

/** SPEC.md §6. Every parameter is optional but kind; DEFAULT_NOISE holds the defaults. */
export interface NoiseOptions {
  kind: NoiseKind;
  /** gaussian: standard deviation in levels. */
  sigma?: number;
  /** salt-pepper: fraction of points turned white or black. */
  rho?: number;
  /** vignetting: coefficients of ρ², ρ⁴, ρ⁶. */
  a?: number;
  b?: number;
  c?: number;
  seed?: number | bigint;
  /** Organized size, for vignetting by pixel; else points are projected. */
  width?: number;
  height?: number;
}

export interface Scene {
  positions: Float32Array;
  /** With the noise applied when one was asked for, else the clean colors. */
  colors: Uint8Array;
  cleanColors: Uint8Array;
  width: number;
  height: number;
}

/** SPEC.md's smoothing defaults, from the Rust core. */
export const DEFAULT_OPTIONS: Readonly<Required<SmoothOptions>>;
/** SPEC.md's noise defaults, from the Rust core. */
export const DEFAULT_NOISE: Readonly<Required<Omit<NoiseOptions, 'kind' | 'width' | 'height'>>>;

export function smooth(positions: Float32Array, colors: ColorInputValues, options?: SmoothOptions, control?: ColorControl): SmoothResult;
export function uqi(reference: Uint8Array, other: Uint8Array, positions?: Float32Array): Quality;
/** SPEC §9's color conventions: how a file's 16-bit values hold 8-bit levels. */
export type ColorConvention = '8-bit' | 'x256' | 'x257';
/**
 * SPEC §11's given points (a viewer's node with its neighbours): the first `ownCount` points are the caller's own,
 * the rest their halo; each own point gets the whole run's result over all of them. Positions are f32 relative to
 * an origin the caller names (givenPoints), colors levels. The result holds the own points only, colors as levels.
 */
export function smoothOwn(positions: Float32Array, colors: Uint8Array, ownCount: number, options?: SmoothOptions): SmoothResult<Uint8Array>;
/** A file's points as smoothOwn takes them: each coordinate less `origin` narrowed to f32, the 16-bit values' levels in `convention`. */
export function givenPoints(coordinates: Float64Array, origin: Float64Array, values: Uint16Array, convention: ColorConvention): { positions: Float32Array; colors: Uint8Array };
/** f64 coordinates (loaders.gl's fp64 positions, a file's scaled x y z) in a run's frame: each less `origin`, narrowed to f32 as the readers narrow it. */
export function localPositions(coordinates: Float64Array, origin: Float64Array): Float32Array;
/** The 16-bit values a file in `convention` stores for new `levels`, a band's old value kept where its level did not change. */
export function storedValues(levels: Uint8Array, values: Uint16Array, convention: ColorConvention): Uint16Array;
/** How `values` hold levels, decided over all of them (SPEC §9): only a whole file's values give the whole run's. */
export function colorConvention(values: Uint16Array): ColorConvention;
/** How far from a point, along x, y and z, the points its result depends on may lie: the halo to gather around own points. */
export function haloAlong(options?: SmoothOptions): Float64Array;

/** Where a COPC is read from: a URL (range requests), a Blob or File, in Node a path, or any source of bytes. */
export type CopcInput = string | URL | Blob | CopcSource;
/** A source of a file's bytes: its size, and exactly `length` bytes at `offset`. */
export interface CopcSource {
  name: string;
  size(): Promise<number>;
  read(offset: number, length: number): Promise<Uint8Array>;
}
export interface CopcNode {
  /** 'depth-x-y-z'. */
  key: string;
  points: number;
  /** Its chunk's byte offset and size in the file. */
  offset: number;
  bytes: number;
  /** Its cube. */
  min: Float64Array;
  max: Float64Array;
}
/** A region's points, in hierarchy order (nodes as the hierarchy lists them, points in node order). */
export interface CopcRegion {
  /** x y z per point, as the file stores them (scaled). */
  coordinates: Float64Array;
  /** New r g b per point, as the file stores them. */
  values: Uint16Array;
  /** New r g b per point, as levels. */
  levels: Uint8Array;
  /** r g b per point before, as levels. */
  before: Uint8Array;
  smoothed: Uint8Array;
  /** Each point's index in the file. */
  indices: Float64Array;
  /** The convention used: the one given, or decided from the points read (region and halo). */
  convention: ColorConvention;
  haloPoints: number;
  nodesRead: number;
  /** With `laz`: the region as a plain LAZ (no COPC VLRs), every dimension kept. */
  laz?: Uint8Array;
}
export interface CopcReader {
  readonly name: string;
  readonly points: number;
  /** ⌊the header's minimum⌋: the run's origin (SPEC §11). */
  readonly origin: Float64Array;
  readonly bounds: { min: Float64Array; max: Float64Array };
  readonly nodes: CopcNode[];
  /** Bytes fetched from the source so far. */
  bytesRead: number;
  /** The points of `box` ([minx, miny, minz, maxx, maxy, maxz], faces included) with the whole run's colors, from the chunks of the nodes near it. `batch` is refused. */
  smoothRegion(box: ArrayLike<number>, options?: SmoothOptions, control?: { colorConvention?: ColorConvention; laz?: boolean }): Promise<CopcRegion>;
  /** Node `index`'s points for a view (its chunk alone): positions relative to `origin`, levels in the convention used. */
  nodePoints(index: number, control?: { colorConvention?: ColorConvention }): Promise<{ positions: Float32Array; colors: Uint8Array; convention: ColorConvention }>;
  free(): void;
}
/**
 * Opens a COPC by its nodes: the head, chunk table and hierarchy are fetched (a few requests), then each region
 * fetches only the chunks of the nodes near it. A URL's server must answer range requests (206); a server that
 * ignores them, a refused cross-origin request, a short answer or a file that changes between requests is named.
 */
export function openCopc(input: CopcInput, control?: { retries?: number; fetchOptions?: RequestInit }): Promise<CopcReader>;
/** The windowed UQI (Wang & Bovik): mean Q over every 8×8 window of an organized width×height cloud whose 64 points have finite positions (all points count without positions). */
export function windowedUqi(reference: Uint8Array, other: Uint8Array, positions: Float32Array | null | undefined, width: number, height: number): WindowedQuality;
/**
 * One worker's part of a lattice run: the points it needs (ascending), the start, end pairs of its own among them,
 * and its members as j, i, len triples (members[j + k] = i + k), to copy them run by run.
 */
export interface LatticeSlab {
  members: Uint32Array;
  owned: Uint32Array;
  runs: Uint32Array;
}
/**
 * How a lattice run (filter 'lattice', method 'original') splits over `count` workers: spatial slabs along the
 * widest axis, each with a halo as wide as the lattice reaches, so that each gives its own points bit for bit the
 * one-lattice colors (what ColorSmoother does). null for options that do not split.
 */
export function latticeSlabs(positions: Float32Array, options: SmoothOptions, count: number): LatticeSlab[] | null;
/** The point count a PLY, LAS/LAZ or PCD header declares, read from the header alone (the file's first bytes are enough): refuse a cloud before reading it. */
export function declaredPoints(bytes: Uint8Array | ArrayBuffer): number;
/** A PLY, LAS/LAZ or PCD file, recognised from its first bytes. */
export function parseCloud(bytes: Uint8Array | ArrayBuffer): CloudFile;
/** A PLY file (another format is an error). */
export function parsePly(bytes: Uint8Array | ArrayBuffer): CloudFile;
/**
 * The file with new colors, in its own container (format: one of its encodings; default the one read).
 * Points flagged in `smoothed` (default: those whose color changed) are rewritten; all else keeps its bytes.
 */
export function writeCloud(cloud: CloudFile, colors: Uint8Array, format?: CloudFormat, smoothed?: Uint8Array): Uint8Array;
/** The same function as writeCloud, under its first name. */
export function writePly(cloud: CloudFile, colors: Uint8Array, format?: CloudFormat, smoothed?: Uint8Array): Uint8Array;
/** A new binary PLY (float xyz, uchar rgb; obj_info size when organized), e.g. to download a generated cloud. */
export function plyFromCloud(positions: Float32Array, colors: Uint8Array, width?: number, height?: number): CloudFile;
export function addNoise(positions: Float32Array, colors: Uint8Array, options: NoiseOptions): Uint8Array;
export function makeScene(
  name: string,
  width: number,
  height: number,
  seed?: number | bigint,
  options?: { depthNoise?: boolean; noise?: NoiseOptions },
): Scene;
export function entropyMap(positions: Float32Array, colors: Uint8Array, radius: number): Float32Array;
export function scenes(): { name: string; description: string }[];
export function defaultOptions(): Required<SmoothOptions>;
/** The core's one sum of a run's statistics: consecutive ranges of one run, ranges run at once (times the longest), or tiles of one cloud. */
export function addStats(total: SmoothStats, part: SmoothStats, how: 'ranges' | 'workers' | 'tiles'): SmoothStats;
/** A file the budget run reads (and an output or scratch file it writes) by offset. */
export interface FileHandle {
  size(): number;
  /** Up to `length` bytes at `offset` (fewer at the end). */
  read(offset: number, length: number): Uint8Array;
  write?(offset: number, bytes: Uint8Array): void;
  truncate?(length: number): void;
  flush?(): void;
  /** Called on scratch files when the run is done with them. */
  close?(): void;
  /** For messages (an input's file name). */
  name?: string;
}
/** Where a budget run keeps its buckets and results, by name (a folder, the origin-private file system). */
export interface ScratchSpace {
  create(name: string): FileHandle;
  open(name: string): FileHandle;
  size(name: string): number;
  remove(name: string): void;
  locate?(name: string): string;
}
export interface MemoryBudget {
  /** Bytes the run may hold. */
  memory: number;
  /** The tiles' side in the file's unit (default: the largest that fits; batch needs one to match a run in tiles). */
  tileSize?: number;
  /** Browser: tiles smoothed at once, a tile worker each, sharing `memory` (default 1). */
  workers?: number;
  /** Points kept for a viewer: a uniform random sample of the valid points, before and after (default 0: none). */
  sample?: number;
}
/** A uniform random sample of a streamed cloud's valid points, in file order. */
export interface BudgetSample {
  /** The cloud's points, of which these were drawn. */
  points: number;
  /** Each drawn point's index in the file, ascending. */
  indices: Float64Array;
  /** x y z per point, as the whole-file reader gives them (relative to the local origin). */
  positions: Float32Array;
  /** r g b per point in the input. */
  before: Uint8Array;
  /** r g b per point in the output; null until it is written. */
  after: Uint8Array | null;
}
/** A run's passes; 'decoding' is the browser's: a LAZ decoded over the workers before the scan. */
export type BudgetPass = 'decoding' | 'scanning' | 'bucketing' | 'smoothing' | 'writing' | 'reference';
/** What a run within a memory budget did. */
export interface BudgetReport {
  stats: SmoothStats;
  tiles: number;
  groups: number;
  tileSize: number;
  largestTile: number;
  plannedBytes: number;
  tempBytes: number;
  /** The temporary storage planned after the scan (the results, a LAZ's decoded records and the largest group's buckets, as the density grid bounds them). */
  plannedTempBytes: number;
  /** About how many points a point has within the radius, itself included, by the scan's density grid (null for the lattice). */
  estimatedNeighbours: number | null;
  /** A radius that would give about ten, by the same estimate. */
  proposedRadius: number | null;
  /** The output against the input over every valid point (sums taken in the write pass); null until written, or under 2 points. */
  quality: Quality | null;
  /** The input and the output against a reference file, over every point valid in both; null without one. */
  againstReference: { input: Quality; output: Quality } | null;
  meanRadius: number | null;
  meanEntropy: number | null;
  format: CloudFormat;
  /** The viewer's sample, if `budget.sample` asked for one (before and after once finished; before only in a plan). */
  sample: BudgetSample | null;
}
/**
 * Smooths a LAS, LAZ, COPC, binary PLY or binary PCD file read through `input` into `output`
 * within `budget`, its temporary files in `scratch`: the bytes `colorsmooth smooth IN OUT --memory`
 * writes. Synchronous: call it in a worker (FileReaderSync, sync access handles) or in Node.
 */
export function smoothWithinBudget(input: FileHandle, output: FileHandle, scratch: ScratchSpace, options: SmoothOptions, budget: MemoryBudget, progress?: (pass: BudgetPass, done: number, total: number) => void, reference?: FileHandle): BudgetReport;
/** Node: smoothWithinBudget over the files at `input` and `output` (written to a temporary file renamed into place; temporary files in `tempDir`, default the output's folder, removed on every outcome). */
export function smoothFileWithinBudget(input: string, output: string, options?: SmoothOptions, budget?: NodeFileBudget): BudgetReport;
/** Node: a file run's budget, where its temporary files go, its progress, and a reference file of the same points to score against. */
export interface NodeFileBudget extends MemoryBudget {
  tempDir?: string;
  onProgress?: (pass: BudgetPass, done: number, total: number) => void;
  /** A file of the same points: the report's `againstReference`. */
  reference?: string;
}
/**
 * Browser: smooths `blob` within `budget` in a worker, its temporary files and its output in the
 * origin-private file system; `file` is the output (disk-backed), kept until `remove()`. Aborting
 * `signal` stops the run and removes what it made.
 */
export function smoothBlobWithinBudget(blob: Blob, options: SmoothOptions, budget: MemoryBudget, control?: BlobRunControl): Promise<StoredRun>;
/** How a browser run within a budget reports and stops: the plan once scanned (a shortfall of storage is refused after it), each pass's progress, an abort. */
export interface BlobRunControl {
  onPlanned?: (plan: BudgetReport) => void;
  onProgress?: (progress: { pass: BudgetPass; done: number; total: number }) => void;
  signal?: AbortSignal;
  /** A file of the same points: the report's `againstReference`. */
  reference?: Blob;
}
/** A browser run's output, in the private file system until `remove()`. */
export interface StoredRun {
  report: BudgetReport & { scratchBytes: number };
  file: File;
  remove(): Promise<void>;
}
/**
 * The building blocks of smoothBlobWithinBudget's workers (budget-worker.js, tile-worker.js), for
 * a caller that runs its own: the run a step at a time — scan and plan, bucket each group, smooth
 * each bucket anywhere (`smoothBucket`), take the tiles' colors back in order, write.
 */
export class BudgetRun {
  /** Scans `input` and plans its tiles; a LAZ's records are read from `decoded` if given (the `decodeRange` outputs of its `decodeRanges`, in order). */
  constructor(input: FileHandle, scratch: ScratchSpace, options: SmoothOptions, budget: MemoryBudget, progress?: (pass: BudgetPass, done: number, total: number) => void, decoded?: FileHandle);
  readonly groups: number;
  report(): BudgetReport;
  /** The viewer's sample before the run, if `budget.sample` asked for one. */
  sample(): BudgetSample | null;
  /** Scores the input and the output against a file of the same points (before `finish`). */
  compareWith(reference: FileHandle): void;
  bucketGroup(group: number): BudgetBucket[];
  /** The jobs that bucket group `group` over `parts` workers, a range of records each (`bucketPart`); null for a LAS-family file. */
  bucketingJobs(group: number, parts: number): BucketingJob[] | null;
  /** Takes in group `group` bucketed apart: each job's `bucketPart` counts, in order, their part files in the scratch space. */
  addBucketed(group: number, counts: BucketingCounts[]): BudgetBucket[];
  /** Takes in bucket `k` of the current group's colors (`smoothBucket`'s bytes), its bucket already removed. */
  addTile(k: number, colors: Uint8Array): void;
  finish(output: FileHandle): BudgetReport;
  free(): void;
}
/** A tile's bucket in a run's scratch space: its bytes are its `parts` files', in order. */
export interface BudgetBucket { name: string; members: number; own: number; key: [number, number]; parts: string[] }
/** A range of a group's records to bucket in another worker (`BudgetRun.bucketingJobs`). */
export interface BucketingJob { origin: [number, number, number]; color_levels: string; side: number; halo: number; keys: [number, number][]; part: number; parts: number; first: number; count: number }
/** What a bucketing part wrote, per tile of the group (for `BudgetRun.addBucketed`). */
export interface BucketingCounts { members: number[]; own: number[]; own_sum: number[]; valid: number }
/** Buckets `job`'s records of `input` into part files of `scratch`: its counts. */
export function bucketPart(input: FileHandle, job: BucketingJob, scratch: ScratchSpace, progress?: (pass: string, done: number, total: number) => void): BucketingCounts;
/** Smooths the bucket `name` of a BudgetRun over `points` points: its colors as bytes, for `addTile`. */
export function smoothBucket(scratch: ScratchSpace, name: string, options: SmoothOptions, points: number): Uint8Array;
/** A LAZ or COPC split into at most `parts` ranges of whole chunks, `[firstPoint, points]`; null if it cannot be decoded apart. */
export function decodeRanges(input: FileHandle, parts: number): [number, number][] | null;
/** Decodes a range of `decodeRanges` into `output`, plainly. */
export function decodeRange(input: FileHandle, firstPoint: number, points: number, output: FileHandle, progress?: (done: number) => void): void;
/** Browser: removes the private file system folders of runs no live tab holds; their names. */
export function removeLeftoverRuns(): Promise<string[]>;
/** Browser: bytes the origin's storage holds, and its quota. */
export function storageUse(): Promise<{ usage: number; quota: number }>;
/** One row of the core's table of smoothing options (`name` is the SmoothOptions key). */
export interface OptionSpec {
  name: keyof SmoothOptions;
  /** snake_case: the tile plan's JSON key. */
  key: string;
  /** The CLI's flag, e.g. --sigma-s. */
  flag: string;
  kind: 'name' | 'number' | 'optionalNumber' | 'integer';
  /** The names a 'name' option takes; null otherwise. */
  choices: string[] | null;
  range: string;
  help: string;
  default: string | number | null;
}
/** The core's table of smoothing options, in the order a page shows them. */
export function optionTable(): OptionSpec[];
export function defaultNoise(): Required<Omit<NoiseOptions, 'kind' | 'width' | 'height'>>;
/** σs when none is given for a point smoothed with `radius` (the radius; a third of it for the lattice). */
export function defaultSigmaS(filter: Filter, radius: number): number;
/** The radius that would give a point about `neighbours` neighbours, were the valid points spread evenly over their x-y extent; null for fewer than two or a flat extent. */
export function radiusForNeighbours(positions: Float32Array, neighbours: number): number | null;
/** The ranges `filter` takes, its default first. */
export function rangesFor(filter: Filter): ColorRange[];
/** 1 for each point whose x, y and z are finite (SPEC §1), else 0. */
export function validPoints(positions: Float32Array): Uint8Array;
/** The colormap of every picture, sampled at `steps` evenly spaced points of [0, 1], r g b per sample. */
export function viridis(steps: number): Uint8Array;
/** This wasm instance's linear memory in bytes (it holds every cloud it was given, and never shrinks). */
export function memoryBytes(): number;

/** A client's colors turned into sRGB levels, and levels back into the client's representation. */
export class ColorInput {
  constructor(colors: ColorInputValues, control?: ColorControl);
  readonly length: number;
  readonly colorSpace: ColorSpace;
  /** The sRGB levels the filters work on. */
  readonly levels: Uint8Array;
  /** The input with new levels where `smoothed` is set and the level changed; every other value kept exactly. */
  finish(levels: Uint8Array, smoothed: Uint8Array): Uint8Array | Uint16Array | Float32Array;
  free(): void;
}

/**
 * A parsed cloud file: its cloud and everything else it holds. Call free() when done. Each array getter copies
 * out of wasm memory: read `positions` and `colors` once, not once a point.
 */
export class CloudFile {
  private constructor();
  /** x y z per point, relative to `origin` (SPEC §9: double and LAS coordinates). */
  readonly positions: Float32Array;
  readonly colors: Uint8Array;
  readonly length: number;
  /** Set for organized clouds (PLY obj_info num_cols / num_rows, PCD HEIGHT > 1). */
  readonly width: number | undefined;
  readonly height: number | undefined;
  readonly container: 'PLY' | 'LAS' | 'PCD';
  readonly format: CloudFormat;
  /** A COPC file (LAZ): written back with its octree, its hierarchy updated for the new chunks. */
  readonly copc: boolean;
  /** What was subtracted from each axis before narrowing to f32. */
  readonly origin: [number, number, number];
  /** PLY's elements; a PCD's fields as one `points` element; a LAS file's points. */
  readonly elements: { name: string; count: number; properties: string[] }[];
  free(): void;
}
/** The first name of CloudFile. */
export { CloudFile as PlyCloud };

/** The index built once; run(start, end) smooths any range, exactly a slice of the whole run. */
export class Smoother {
  constructor(positions: Float32Array, colors: Uint8Array, options?: SmoothOptions);
  readonly length: number;
  run(start: number, end: number): SmoothResult;
  free(): void;
}

export interface Progress {
  done: number;
  total: number;
  /** done / total, 0..1. */
  fraction: number;
  elapsedMs: number;
}

export interface RunControl extends ColorControl {
  onProgress?: (progress: Progress) => void;
  /** Aborting terminates the workers and rejects with an AbortError. */
  signal?: AbortSignal;
}

/** Smooths in a pool of Web Workers (browser) or worker threads (Node). */
export class ColorSmoother {
  /** workers: default navigator.hardwareConcurrency (browser) or os.availableParallelism() (Node). */
  constructor(config?: { workers?: number });
  /** Resolves the colors in the input's representation (Float32 with outputFloat). */
  smooth(
    positions: Float32Array,
    colors: ColorInputValues,
    options?: SmoothOptions,
    control?: RunControl,
  ): Promise<SmoothResult & { stats: SmoothStats & { elapsedMs: number; workers: number; /** The largest worker's wasm memory, bytes. */ workerMemoryBytes: number } }>;
  /** Stops the workers; the next smooth() starts new ones. */
  terminate(): void | Promise<void>;
  /** Browser: a file of any size smoothed within `budget`, this smoother's workers tiles at once (smoothBlobWithinBudget). */
  smoothFile(blob: Blob, options: SmoothOptions, budget: MemoryBudget, control?: BlobRunControl): Promise<StoredRun>;
  /** Node: smoothFileWithinBudget on the calling thread; resolves its report. */
  smoothFile(input: string, output: string, options?: SmoothOptions, budget?: NodeFileBudget): Promise<BudgetReport>;
}
