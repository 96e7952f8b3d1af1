// Browser test of the web UI in Debian's chromium, driven by npm playwright-core, headless,
// WebGL through SwiftShader: upload the sample pair, wait for the head, check that the 3D
// viewer drew it (canvas pixels neither blank nor uniform), open the review page, drag one
// landmark, refit, approve. With PHOTOHEAD_SCREENSHOT_DIR set, saves service_upload.png and
// service_review.png there (docs/ holds the committed ones).
// usage: node browser_test.mjs PHOTOHEAD_BINARY NODE_MODULES_DIR
import { spawn, execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { createRequire } from 'node:module';

const [binary, modules] = process.argv.slice(2);
const require = createRequire(join(modules, 'noop.js'));
const { chromium } = require('playwright-core');
const shots = process.env.PHOTOHEAD_SCREENSHOT_DIR;
const work = mkdtempSync(join(tmpdir(), 'photohead-browser-'));
let server = null;
let browser = null;

function fail(msg) { throw new Error(msg); }

async function startServer() {
  server = spawn(binary, ['serve', '--port', '0', '--data', join(work, 'data'), '--texture-size', '1024'],
    { stdio: ['ignore', 'pipe', 'inherit'] });
  return new Promise((resolve, reject) => {
    let out = '';
    server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) resolve(`http://127.0.0.1:${m[1]}`);
    });
    server.on('exit', (code) => reject(new Error(`photohead serve exited with ${code}`)));
    setTimeout(() => reject(new Error('photohead serve did not start in 60 s')), 60000);
  });
}

// Fraction of canvas pixels unlike the viewer's background, and distinct (quantised) colours.
async function canvasStats(page) {
  return page.evaluate(() => {
    const c = document.getElementById('viewer');
    const t = document.createElement('canvas');
    t.width = c.width; t.height = c.height;
    const g = t.getContext('2d');
    g.drawImage(c, 0, 0);
    const d = g.getImageData(0, 0, t.width, t.height).data;
    const bg = [d[0], d[1], d[2]];
    let off = 0;
    const colours = new Set();
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 30) off++;
      colours.add((d[i] >> 3) << 10 | (d[i + 1] >> 3) << 5 | (d[i + 2] >> 3));
    }
    return { width: t.width, height: t.height, head_fraction: off / (d.length / 4), colours: colours.size };
  });
}

async function expectHeadDrawn(page, where) {
  await page.waitForSelector('#viewer[data-loaded="1"]', { timeout: 60000 });
  const s = await canvasStats(page);
  console.log(`${where}: viewer ${s.width}x${s.height}, ${(100 * s.head_fraction).toFixed(1)}% head pixels, ${s.colours} colours`);
  if (s.width < 100 || s.head_fraction < 0.03 || s.colours < 64) fail(`${where}: the 3D viewer did not draw the head`);
}

async function main() {
  const base = await startServer();
  execFileSync(binary, ['synth', '--out', join(work, 'pair'), '--seed', '7', '--width', '960', '--height', '1200',
    '--format', 'jpg'], { stdio: 'ignore' });
  // A fresh profile folder per run (playwright passes it as --user-data-dir).
  browser = await chromium.launchPersistentContext(join(work, 'profile'), {
    executablePath: process.env.PHOTOHEAD_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    viewport: { width: 1400, height: 1000 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--use-gl=swiftshader', '--enable-unsafe-swiftshader'],
  });
  const page = browser.pages()[0] || await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => {
    if (m.type() === 'error' && !m.text().startsWith('Failed to load resource')) errors.push(m.text());
  });
  page.on('response', (r) => { if (r.status() >= 400) errors.push(`${r.status()} ${r.url()}`); });

  // Upload page.
  await page.goto(`${base}/`);
  await page.setInputFiles('#front', join(work, 'pair/front.jpg'));
  await page.setInputFiles('#profile', join(work, 'pair/profile.jpg'));
  await page.click('#submit');
  await page.waitForSelector('#status[data-state="awaiting_review"]', { timeout: 180000 });
  await expectHeadDrawn(page, 'upload page');
  if (shots) await page.screenshot({ path: join(shots, 'service_upload.png') });

  // Review page of that head.
  await page.click('#review-link');
  await page.waitForSelector('#front-overlay circle[data-id="ibug.8"]', { timeout: 30000 });
  await expectHeadDrawn(page, 'review page');
  const id = await page.textContent('#head-id');
  const chin = page.locator('#front-overlay circle[data-id="ibug.8"]');
  await chin.scrollIntoViewIfNeeded();
  const circle = await chin.boundingBox();
  const x = circle.x + circle.width / 2, y = circle.y + circle.height / 2;
  await page.mouse.move(x, y);
  await page.mouse.down();
  await page.mouse.move(x + 6, y + 10, { steps: 5 });
  await page.mouse.up();
  if ((await page.textContent('#moved-count')) !== '1') fail('the dragged landmark was not recorded');
  await page.click('#refit');
  await page.waitForSelector('#refit-status[data-version="2"]', { timeout: 180000 });
  await page.waitForSelector('#compare figure', { timeout: 30000 });
  await expectHeadDrawn(page, 'review page after refit');
  // Preview an expression (a morph target of the GLB) for the screenshot.
  const morphs = await page.$$eval('#morph option', (os) => os.map((o) => o.value));
  const pick = morphs.find((m) => /joy|smile|happ/i.test(m)) || morphs.find((m) => /viseme/i.test(m)) || morphs[1];
  if (!pick) fail('the GLB has no morph targets');
  await page.selectOption('#morph', pick);
  if (shots) await page.screenshot({ path: join(shots, 'service_review.png'), fullPage: true });
  await page.fill('#note', 'chin point moved down; refit looks right');
  await page.click('#approve');
  await page.waitForSelector('#decision-status[data-state="approved"]', { timeout: 30000 });

  const head = await (await fetch(`${base}/v1/heads/${id}`)).json();
  if (head.state !== 'approved' || head.version !== 2 || !head.versions[1].corrected)
    fail(`unexpected head after review: ${JSON.stringify(head)}`);
  const corrected = await (await fetch(`${base}/v1/heads/${id}/landmarks.json?version=2`)).json();
  if (!corrected.front || corrected.front[0].id !== 'ibug.8') fail('the correction did not reach the server');
  if (errors.length) fail(`browser errors: ${errors.join(' | ')}`);
  console.log(`head ${id}: approved at version 2 after a landmark correction`);
}

let code = 0;
try {
  await main();
  console.log('1 passed, 0 failed');
} catch (e) {
  console.error(`FAILED: ${e.message}`);
  console.log('0 passed, 1 failed');
  code = 1;
} finally {
  if (browser) await browser.close().catch(() => {});
  if (server) server.kill('SIGTERM');
  rmSync(work, { recursive: true, force: true });
}
process.exit(code);
