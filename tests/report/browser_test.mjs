// Opens a `cmap report` page in Debian's Chromium, headless, and checks it
// as a reader would see it: no console error, no failed load, every expected
// figure present with its SVG drawn, and the 3-D canvas rendered; a
// screenshot of each must not be blank.
//
//   node browser_test.mjs INDEX_HTML SCREENSHOT_DIR FIGURE_ID...
//
// Exit 0 when every check passed, 1 otherwise (Chromium missing included:
// scripts/deps.sh installs it). Run by report_browser_test.cpp.
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [indexHtml, screenshotDir, ...figureIds] = process.argv.slice(2);
const executablePath = process.env.CMAP_CHROMIUM || '/usr/bin/chromium';
let passed = 0;
let failed = 0;
function check(ok, what) {
  if (ok) ++passed; else ++failed;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
}

// Share of pixels of a PNG screenshot that differ from its most common
// colour, and the number of distinct colours: decoded by the browser's own
// PNG decoder on a blank page (no drawing code of ours in between).
async function pixelStats(page, png) {
  return page.evaluate(async (base64) => {
    const image = new Image();
    image.src = 'data:image/png;base64,' + base64;
    await image.decode();
    const canvas = document.createElement('canvas');
    canvas.width = image.width;
    canvas.height = image.height;
    const context = canvas.getContext('2d');
    context.drawImage(image, 0, 0);
    const pixels = context.getImageData(0, 0, image.width, image.height).data;
    const counts = new Map();
    for (let i = 0; i < pixels.length; i += 4) {
      const key = (pixels[i] << 16) | (pixels[i + 1] << 8) | pixels[i + 2];
      counts.set(key, (counts.get(key) || 0) + 1);
    }
    const total = pixels.length / 4;
    const dominant = Math.max(...counts.values());
    return { nonBackground: 1 - dominant / total, colours: counts.size, width: image.width, height: image.height };
  }, png.toString('base64'));
}

async function main() {
  if (!fs.existsSync(executablePath)) {
    check(false, `Chromium at ${executablePath} (scripts/deps.sh installs Debian's chromium)`);
    return;
  }
  fs.mkdirSync(screenshotDir, { recursive: true });
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'cmap-report-chromium-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath,
    headless: true,
    viewport: { width: 1500, height: 1000 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync',
           // WebGL without a GPU: SwiftShader, which Chromium only uses when asked.
           '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  try {
    await checkPage(context);
  } finally {
    await context.close();
    fs.rmSync(userDataDir, { recursive: true, force: true });
  }
}

async function checkPage(context) {
  const page = await context.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console error: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => problems.push(`failed load: ${r.url()} ${r.failure()?.errorText}`));
  page.on('response', (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`); });
  const requests = [];
  page.on('request', (r) => requests.push(r.url()));
  await page.goto(pathToFileURL(path.resolve(indexHtml)).href, { waitUntil: 'load' });
  const rendered = await page.waitForSelector('#cloud-view[data-rendered="true"]', { timeout: 30000 })
    .then(() => true, () => false);
  check(rendered, '3-D view drew its first frame (canvas data-rendered)');
  check(requests.every((u) => u.startsWith('file:') || u.startsWith('data:')),
        `only local files loaded (${requests.length} requests)`);
  const table = await page.$$eval('#robot-table tr', (rows) => rows.length);
  check(table >= 2, `robot table has rows (${table - 1} robots)`);
  const analysis = await context.newPage();
  for (const id of figureIds) await checkFigure(page, analysis, id);
  await checkCanvas(page, analysis);
  await page.screenshot({ path: path.join(screenshotDir, 'page.png'), fullPage: true });
  for (const p of problems) check(false, p);
  check(problems.length === 0, 'no console error and no failed load');
}

async function checkFigure(page, analysis, id) {
  const figure = await page.$(`figure.plot#fig-${id}`);
  check(figure !== null, `figure ${id} is in the DOM`);
  if (!figure) return;
  const drawn = await figure.evaluate((f) => {
    const svg = f.querySelector('svg');
    if (!svg) return { elements: 0, width: 0 };
    return { elements: svg.querySelectorAll('path, image, rect, polyline').length,
             width: svg.getBoundingClientRect().width };
  });
  check(drawn.elements >= 10 && drawn.width > 100,
        `figure ${id} holds a drawn SVG (${drawn.elements} elements, ${Math.round(drawn.width)} px wide)`);
  await figure.scrollIntoViewIfNeeded();
  const png = await figure.screenshot({ path: path.join(screenshotDir, `${id}.png`) });
  const stats = await pixelStats(analysis, png);
  check(stats.nonBackground > 0.02 && stats.colours > 4,
        `figure ${id} screenshot is not blank (${(100 * stats.nonBackground).toFixed(1)} % drawn, ${stats.colours} colours)`);
}

async function checkCanvas(page, analysis) {
  const canvas = await page.$('#cloud-view');
  await canvas.scrollIntoViewIfNeeded();
  const png = await canvas.screenshot({ path: path.join(screenshotDir, 'cloud-view.png') });
  const stats = await pixelStats(analysis, png);
  check(stats.nonBackground > 0.02 && stats.colours > 8,
        `3-D view screenshot is not blank (${(100 * stats.nonBackground).toFixed(1)} % drawn, ${stats.colours} colours, ${stats.width}x${stats.height})`);
}

try {
  await main();
} catch (e) {
  check(false, `browser test crashed: ${e.stack || e}`);
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 && passed > 0 ? 0 : 1);
