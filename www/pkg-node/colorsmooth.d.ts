/* tslint:disable */
/* eslint-disable */

/**
 * A parsed PLY file: its cloud, and everything else it held for writing back.
 */
export class PlyCloud {
    private constructor();
    free(): void;
    [Symbol.dispose](): void;
    /**
     * Colors, r g b per point.
     */
    readonly colors: Uint8Array;
    /**
     * The elements: `[{ name, count, properties: [names] }]`.
     */
    readonly elements: Array<any>;
    /**
     * The body format read: "ascii", "binary_little_endian" or "binary_big_endian".
     */
    readonly format: string;
    /**
     * Rows of an organized cloud.
     */
    readonly height: number | undefined;
    /**
     * Number of points.
     */
    readonly length: number;
    /**
     * Positions, x y z per point (NaN for points without depth).
     */
    readonly positions: Float32Array;
    /**
     * Columns of an organized cloud.
     */
    readonly width: number | undefined;
}

/**
 * A cloud prepared for smoothing: the index is built once, then any index
 * range can be smoothed; the slices of a split equal the single run.
 */
export class Smoother {
    free(): void;
    [Symbol.dispose](): void;
    /**
     * `new Smoother(positions: Float32Array, colors: Uint8Array, options?)`.
     */
    constructor(positions: any, colors: any, options: any);
    /**
     * Smooths points `start..end` (end exclusive).
     */
    run(start: number, end: number): object;
    /**
     * Number of points.
     */
    readonly length: number;
}

/**
 * `addNoise(positions, colors, { kind, sigma, rho, a, b, c, seed, width, height })`:
 * new colors (SPEC §6); width and height mark an organized cloud (vignetting).
 */
export function addNoise(positions: any, colors: any, options: any): Uint8Array;

/**
 * `entropyMap(positions, colors, radius)`: H(S(i, r)) per point, NaN for invalid points.
 */
export function entropyMap(positions: any, colors: any, radius: number): Float32Array;

/**
 * `makeScene(name, width, height, seed?, { depthNoise, noise }?)`: a synthetic
 * frame, `{ positions, colors, cleanColors, width, height }`; `colors` carry
 * the noise when one is given (`noise` takes addNoise's options).
 */
export function makeScene(name: string, width: number, height: number, seed: any, options: any): object;

/**
 * `parsePly(bytes)`: a PLY file from a Uint8Array or an ArrayBuffer.
 */
export function parsePly(bytes: any): PlyCloud;

/**
 * `scenes()`: `[{ name, description }]` of the built-in scenes.
 */
export function scenes(): Array<any>;

/**
 * `smooth(positions, colors, options?)`: the whole cloud in one call.
 */
export function smooth(positions: any, colors: any, options: any): object;

/**
 * The last resort: a panic (a bug) is reported on the console instead of
 * vanishing into "unreachable executed".
 */
export function start(): void;

/**
 * `uqi(reference, other, positions?)`: `{ uqi, bands, mse, psnr, n }` over the
 * points with finite positions (all points when no positions are given).
 */
export function uqi(reference: any, other: any, positions: any): object;

/**
 * `writePly(cloud, colors, format?, smoothed?)`: the file with new colors.
 * Points flagged in `smoothed` (default: those whose color changed) are
 * rewritten in their own property type; all else keeps its bytes.
 */
export function writePly(cloud: PlyCloud, colors: any, format?: string | null, smoothed?: Uint8Array | null): Uint8Array;
