// A survey of many files smoothed as one cloud by the CLI (SPEC §11):
// real files cut into tiles by laspy (scripts/cut_tiles.py: LAS beside
// LAZ, every dimension and VLR kept), `smooth TILE… --out-dir DIR` gives
// every point the colors of the one file smoothed whole, laspy checks
// each tile (scripts/check_survey.py), the VPC beside them indexes them;
// files in other coordinate systems and clashing names are refused by name.
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import { copyFileSync, existsSync, mkdirSync, mkdtempSync, readdirSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, test } from 'node:test';
import { root } from './helpers.mjs';

const cli = fileURLToPath(new URL('target/release/colorsmooth', root));
const fixtures = fileURLToPath(new URL('tests/fixtures/lidar/', root));
const script = (name) => fileURLToPath(new URL(`scripts/${name}`, root));
const dir = mkdtempSync(join(tmpdir(), 'colorsmooth-survey-'));
after(() => rmSync(dir, { recursive: true, force: true }));

/** The whole file with its header's bounds those of its points, as the tiles' are (SPEC §11: a set's origin is ⌊the least header minimum⌋). */
const TIGHTEN = `
import sys, laspy
las = laspy.read(sys.argv[1])
keep = [v for v in las.header.vlrs if v.user_id != 'copc']
las.header.vlrs.clear(); las.header.vlrs.extend(keep)
las.evlrs = None
las.update_header()
las.write(sys.argv[2])
`;

const cases = [
  { name: 'pdal-1.2-with-color.las', radius: 150, side: 600 },
  { name: 'pdal-autzen_clip_native.copc.laz', radius: 20, side: 40 },
  { name: 'pdal-sample_c_thin.las', radius: 3, side: 8 },
];
const methods = [
  ['--filter', 'bilateral', '--sigma-c', '25'],
  ['--filter', 'gaussian', '--method', 'discrimination'],
  ['--filter', 'gaussian', '--method', 'variation'],
  ['--filter', 'lattice'],
];

test('real files cut into tiles smooth as one set to the colors of the one file smoothed whole', () => {
  for (const { name, radius, side } of cases) {
    const at = join(dir, name);
    mkdirSync(at);
    const cut = execFileSync('python3', [script('cut_tiles.py'), join(fixtures, name), join(at, 'tiles'), '--grid', '3', '--laz-every', '2'], { encoding: 'utf8' });
    const tiles = cut.trim().split('\n').map((line) => line.split(' ')[0]);
    assert.ok(tiles.length >= 6, `${name}: ${cut}`);
    assert.ok(tiles.some((t) => t.endsWith('.las')) && tiles.some((t) => t.endsWith('.laz')), `${name}: LAS and LAZ`);
    const whole = join(at, 'whole.las');
    execFileSync('python3', ['-c', TIGHTEN, join(fixtures, name), whole]);
    for (const method of methods) {
      const what = `${name} ${method.join(' ')}`;
      const options = ['--radius', String(radius), ...method];
      const out = join(at, `out-${method[1]}-${method[3] ?? ''}`);
      execFileSync(cli, ['smooth', whole, join(at, 'whole-smoothed.las'), ...options]);
      const said = JSON.parse(execFileSync(cli, ['smooth', ...tiles, '--out-dir', out, '--tile-size', String(side), '--json', ...options], { encoding: 'utf8' }));
      assert.equal(said.files.length, tiles.length, what);
      assert.ok(said.tiles > 1, `${what}: several tiles (${said.tiles})`);
      const pairs = tiles.flatMap((t) => [t, join(out, t.split('/').pop())]);
      const checked = execFileSync('python3', [script('check_survey.py'), join(at, 'whole-smoothed.las'), ...pairs], { encoding: 'utf8' });
      assert.match(checked, /have the whole run's colors/, what);
      // The VPC indexes every output: its count and box from its header.
      const vpc = JSON.parse(readFileSync(join(out, 'index.vpc'), 'utf8'));
      assert.equal(vpc.type, 'FeatureCollection');
      assert.equal(vpc.features.length, tiles.length, what);
      const counts = vpc.features.map((f) => f.properties['pc:count']);
      assert.equal(counts.reduce((a, b) => a + b, 0), said.points, what);
      for (const feature of vpc.features) {
        assert.ok(existsSync(join(out, feature.assets.data.href)), feature.assets.data.href);
        const [x0, y0, z0, x1, y1, z1] = feature.properties['proj:bbox'];
        assert.ok(x0 <= x1 && y0 <= y1 && z0 <= z1, JSON.stringify(feature.properties['proj:bbox']));
        assert.equal(feature.stac_version, '1.0.0');
      }
      // Nothing left behind but the outputs and the VPC.
      assert.deepEqual(readdirSync(out).sort(), [...tiles.map((t) => t.split('/').pop()), 'index.vpc'].sort(), what);
    }
  }
});

test('a set whose files are in other coordinate systems, or would clash, is refused by name', () => {
  const named = join(fixtures, 'pdal-1.2-with-color.copc.laz');
  const unnamed = join(fixtures, 'pdal-1.2-with-color.las');
  const out = join(dir, 'mixed');
  const refused = spawnSync(cli, ['smooth', named, unnamed, '--out-dir', out, '--radius', '150'], { encoding: 'utf8' });
  assert.notEqual(refused.status, 0);
  for (const part of ['pdal-1.2-with-color.copc.laz', 'pdal-1.2-with-color.las', 'COMPD_CS', 'no coordinate system', '--any-crs']) {
    assert.ok(refused.stderr.includes(part), `${refused.stderr} names ${part}`);
  }
  assert.ok(!existsSync(join(out, 'pdal-1.2-with-color.las')), 'nothing written');
  // Taken as they are when asked.
  execFileSync(cli, ['smooth', named, unnamed, '--out-dir', out, '--radius', '150', '--any-crs']);
  assert.ok(existsSync(join(out, 'pdal-1.2-with-color.las')) && existsSync(join(out, 'index.vpc')));
  // A file without colors: refused by name, or copied unchanged beside the others.
  const gray = join(dir, 'gray.las');
  execFileSync('python3', ['-c', 'import sys, laspy; laspy.convert(laspy.read(sys.argv[1]), point_format_id=1).write(sys.argv[2])', unnamed, gray]);
  const colorless = spawnSync(cli, ['smooth', unnamed, gray, '--out-dir', join(dir, 'gray-out'), '--radius', '150'], { encoding: 'utf8' });
  assert.notEqual(colorless.status, 0);
  assert.ok(colorless.stderr.includes('gray.las') && colorless.stderr.includes('--skip-colorless'), colorless.stderr);
  execFileSync(cli, ['smooth', unnamed, gray, '--out-dir', join(dir, 'gray-out'), '--radius', '150', '--skip-colorless']);
  assert.ok(readFileSync(join(dir, 'gray-out', 'gray.las')).equals(readFileSync(gray)), 'copied unchanged');
  const smoothedAlone = join(dir, 'alone.las');
  execFileSync(cli, ['smooth', unnamed, smoothedAlone, '--radius', '150']);
  assert.ok(readFileSync(join(dir, 'gray-out', 'pdal-1.2-with-color.las')).equals(readFileSync(smoothedAlone)), 'the colored file smoothed on its own');
  // A radius below the points' spacing is named, with one that would do.
  const tiny = spawnSync(cli, ['smooth', unnamed, '--out-dir', join(dir, 'tiny'), '--radius', '1'], { encoding: 'utf8' });
  assert.equal(tiny.status, 0, tiny.stderr);
  assert.match(tiny.stderr, /next to nothing to average.*about --radius \d+/s);
  // Two inputs of one name would be one output.
  mkdirSync(join(dir, 'other'));
  copyFileSync(unnamed, join(dir, 'other', 'pdal-1.2-with-color.las'));
  const clash = spawnSync(cli, ['smooth', unnamed, join(dir, 'other', 'pdal-1.2-with-color.las'), '--out-dir', join(dir, 'clash'), '--radius', '150'], { encoding: 'utf8' });
  assert.notEqual(clash.status, 0);
  assert.match(clash.stderr, /would both be written to/);
  // An output over its own input.
  const over = spawnSync(cli, ['smooth', join(dir, 'other', 'pdal-1.2-with-color.las'), '--out-dir', join(dir, 'other'), '--radius', '150'], { encoding: 'utf8' });
  assert.notEqual(over.status, 0);
  assert.match(over.stderr, /written over itself/);
});

test('a survey of more files than the soft limit on open files allows still smooths', () => {
  const many = join(dir, 'many');
  const cut = execFileSync('python3', [script('cut_tiles.py'), join(fixtures, 'pdal-sample_c_thin.las'), many, '--grid', '8'], { encoding: 'utf8' });
  const tiles = cut.trim().split('\n').map((line) => line.split(' ')[0]);
  assert.ok(tiles.length > 40, `${tiles.length} tiles`);
  // Each input and output is open at once: 64 descriptors are too few unless the tool raises its limit.
  const out = join(dir, 'many-out');
  const done = spawnSync('sh', ['-c', 'ulimit -Sn 64 && exec "$0" "$@"', cli, 'smooth', ...tiles, '--out-dir', out, '--radius', '3'], { encoding: 'utf8' });
  assert.equal(done.status, 0, done.stderr);
  assert.equal(readdirSync(out).length, tiles.length + 1);
});
