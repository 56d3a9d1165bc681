// Headless Debian chromium through playwright-core, for the browser tests.
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { serve } from '../../scripts/serve.mjs';

export const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';

/**
 * The demo page (`www/`) served here and open, ready, in headless chromium;
 * `watch(page)` runs before it loads (to listen for errors and crashes).
 * `close()` ends the browser and the server.
 */
export async function openDemoPage(viewport, watch = () => {}) {
  const server = await serve(fileURLToPath(new URL('../../www/', import.meta.url)));
  const browser = await launch();
  const page = await browser.newPage({ viewport, acceptDownloads: true });
  watch(page);
  await page.goto(server.url);
  await page.waitForSelector('body[data-ready=true]', { timeout: 30000 });
  const close = async () => {
    await browser.close();
    await server.close();
  };
  return { page, close };
}

const ARGS = ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync'];

function chromiumPath() {
  if (!existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} is missing: scripts/setup.sh installs Debian's chromium`);
  return CHROMIUM;
}

/** Headless chromium with a fresh incognito profile (its private file system held in memory). */
export async function launch() {
  return chromium.launch({ executablePath: chromiumPath(), args: ARGS });
}

/**
 * Headless chromium with the profile folder `dir`, as a user's browser
 * runs: its private file system on disk. (An incognito profile keeps it in
 * memory, where each write costs about a millisecond and every stored byte
 * counts in the tab's memory — not what a user's tab measures.) A context,
 * closed with `close()`.
 */
export async function launchWithProfile(dir) {
  return chromium.launchPersistentContext(dir, { executablePath: chromiumPath(), args: ARGS });
}
