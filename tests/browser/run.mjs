// Browser tests of the explorer: `sdfray serve` in Debian's headless Chromium,
// driven by Playwright (playwright-core: no browser download).
//
//   cargo build --release -p sdfray && node tests/browser/run.mjs
//
// Starts the release binary on a free loopback port with a temporary scene
// file, runs every test in one fresh browser profile, writes a screenshot of
// each panel to docs/explorer/, stops the server, and prints `N passed, M
// failed` (exit status 1 if any failed). Environment: SDFRAY_BIN (the binary,
// default target/release/sdfray), CHROMIUM (default /usr/bin/chromium),
// SCREENSHOTS=0 to leave docs/explorer/ alone.

import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync, readFileSync, copyFileSync, mkdirSync, utimesSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import assert from 'node:assert/strict';

const here = dirname(fileURLToPath(import.meta.url));
const root = resolve(here, '..', '..');
const BIN = process.env.SDFRAY_BIN || join(root, 'target', 'release', 'sdfray');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const SHOTS = process.env.SCREENSHOTS !== '0';
const SHOT_DIR = join(root, 'docs', 'explorer');
const TOTAL_LIMIT_MS = 300_000;

const work = mkdtempSync(join(tmpdir(), 'sdfray-browser-'));
const sceneFile = join(work, 'scene.rhai');
copyFileSync(join(root, 'crates', 'sdfray', 'assets', 'scenes', 'showcase.rhai'), sceneFile);

let server = null, context = null;
const cleanup = async () => {
  if (context) await context.close().catch(() => {});
  if (server && server.exitCode === null) server.kill('SIGTERM');
  rmSync(work, { recursive: true, force: true });
};
const watchdog = setTimeout(async () => {
  console.error(`browser tests: over the time limit of ${TOTAL_LIMIT_MS / 1000} s, stopping`);
  await cleanup();
  console.log('0 passed, 1 failed');
  process.exit(1);
}, TOTAL_LIMIT_MS);

// ---- the server -------------------------------------------------------------------------

function startServer() {
  return spawnServer(sceneFile, (p) => { server = p; });
}

// `sdfray serve FILE` on a free port: its URL once it prints it (`keep` is given
// the process first, so that whoever started it can stop it).
function spawnServer(file, keep) {
  return new Promise((ok, fail) => {
    const server = spawn(BIN, ['serve', file, '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
    keep(server);
    let out = '', err = '';
    const t = setTimeout(() => fail(new Error(`the server printed no URL within 20 s: ${out}${err}`)), 20_000);
    server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) { clearTimeout(t); ok(m[0]); }
    });
    server.stderr.on('data', (d) => { err += d; });
    server.on('error', (e) => { clearTimeout(t); fail(new Error(`cannot start ${BIN}: ${e.message}`)); });
    server.on('exit', (code) => { clearTimeout(t); fail(new Error(`the server exited (${code}): ${err}`)); });
  });
}

// ---- helpers ----------------------------------------------------------------------------

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function until(what, fn, ms = 10_000) {
  const end = Date.now() + ms;
  let last;
  for (;;) {
    try { const v = await fn(); if (v) return v; } catch (e) { last = e; }
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}${last ? `: ${last.message}` : ''}`);
    await sleep(50);
  }
}

async function center(page, selector) {
  const b = await page.locator(selector).first().boundingBox();
  assert.ok(b, `${selector} is on screen`);
  return [b.x + b.width / 2, b.y + b.height / 2];
}

async function drag(page, from, to, steps = 12) {
  await page.mouse.move(from[0], from[1]);
  await page.mouse.down();
  for (let i = 1; i <= steps; i++) {
    await page.mouse.move(from[0] + (to[0] - from[0]) * i / steps, from[1] + (to[1] - from[1]) * i / steps);
    await sleep(16);
  }
  await page.mouse.up();
}

async function open(page, url, panel) {
  await page.goto(`${url}#${panel}`);
  await until('the page to start', () => page.evaluate(() => document.body.dataset.ready === 'true'));
  await until(`the ${panel} panel`, () => page.evaluate((p) => document.body.dataset.panel === p, panel));
}

async function shot(page, name) {
  if (!SHOTS) return;
  mkdirSync(SHOT_DIR, { recursive: true });
  await sleep(150);
  await page.screenshot({ path: join(SHOT_DIR, `${name}.png`), fullPage: false });
}

// Mean and spread of the canvas pixels (a blank canvas has no spread).
async function canvasStats(page) {
  return page.evaluate(() => {
    const c = document.getElementById('render-canvas');
    if (!c.width || !c.height) return { w: 0, h: 0, mean: 0, sd: 0, frames: 0 };
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let s = 0, s2 = 0, n = 0;
    for (let i = 0; i < d.length; i += 16) { const v = (d[i] + d[i + 1] + d[i + 2]) / 3; s += v; s2 += v * v; n++; }
    const mean = s / n;
    return { w: c.width, h: c.height, mean, sd: Math.sqrt(Math.max(0, s2 / n - mean * mean)), frames: +(c.dataset.frames || 0), last: c.dataset.last };
  });
}

// Whether the 3D panel is done with its last view: an error shown, or the full
// frame (which follows the preview once the view is still) drawn with nothing in
// flight. A late error would come before that, so an absence checked after it means
// something.
async function settled(page, box) {
  if (await box.isVisible()) return true;
  return (await canvasStats(page)).last === 'full' && (await page.locator('#render-busy').isHidden());
}

// The 3D panel on the served file, its first frame drawn and its text loaded:
// the editor, the Save button and the file's text.
async function servedEditor(page, url) {
  await open(page, url, 'render');
  await until('a frame', async () => (await canvasStats(page)).frames > 0, 60_000);
  const ta = page.locator('#render-editor textarea');
  const save = page.locator('#render-save');
  const text = readFileSync(sceneFile, 'utf8');
  await until('the served text', async () => (await ta.inputValue()) === text, 15_000);
  return { ta, save, text };
}

const stepCount = (page) => page.locator('#step-count').getAttribute('data-steps').then(Number);

// ---- the tests --------------------------------------------------------------------------

const tests = [];
const test = (name, fn) => tests.push({ name, fn });

test('the page loads with four panels and no script errors', async ({ page, url, errors }) => {
  await open(page, url, 'stepping');
  assert.equal(await page.title(), 'sdfray explorer');
  assert.equal(await page.locator('.tabs a').count(), 4);
  await until('the first trace', async () => (await stepCount(page)) > 0);
  await until('the field background', () => page.locator('#step-svg .surface').count());
  assert.match(await page.locator('#served-badge').innerText(), /scene\.rhai/);
  assert.deepEqual(errors, []);
});

test('stepping: dragging the circle changes the step count', async ({ page, url }) => {
  await open(page, url, 'stepping');
  await until('the first trace', async () => (await stepCount(page)) > 0);
  const before = await stepCount(page);
  const outcome = await page.locator('#step-count').getAttribute('data-outcome');
  assert.equal(outcome, 'hit');
  const c = await center(page, '#step-svg [data-drag=circle]');
  // move the circle up and out of the ray's way: the ray misses and takes another number of steps
  await drag(page, c, [c[0] + 10, c[1] - 190]);
  await until('a new step count', async () => (await stepCount(page)) !== before);
  const after = await stepCount(page);
  assert.notEqual(after, before, `steps before ${before}, after ${after}`);
  // the readout and the drawing agree with the trace
  assert.equal(await page.locator('#step-svg g.ray').getAttribute('data-steps'), String(after));
  assert.ok((await page.locator('#step-svg circle.ring').count()) > 0);
  // put it back for the screenshot: the article's figure, rings converging on the circle
  await page.click('#step-reset');
  await until('the reset trace', async () => (await stepCount(page)) === before);
  await page.mouse.move(...(await center(page, '#step-svg [data-drag=circle]')));
  await until('the cursor value', async () => (await page.locator('#step-cursor').innerText()).includes('='));
  await shot(page, 'stepping');
});

test('stepping: a handle dragged past the figure stays inside it', async ({ page, url }) => {
  await open(page, url, 'stepping');
  await until('the first trace', async () => (await stepCount(page)) > 0);
  const box = await page.locator('#step-svg').boundingBox();
  for (const sel of ['[data-drag=origin]', '[data-drag=circle]']) {
    const c = await center(page, `#step-svg ${sel}`);
    await drag(page, c, [box.x + box.width + 400, box.y - 300]);
    // (redrawn after the drag: it must come to rest inside the figure)
    const inside = async () => {
      const [x, y] = await center(page, `#step-svg ${sel}`);
      return x > box.x && x < box.x + box.width && y > box.y && y < box.y + box.height;
    };
    await until(`${sel} inside ${JSON.stringify(box)}`, inside);
  }
  await page.click('#step-reset');
});

test('stepping: step-by-step mode shows one ring and the update rule', async ({ page, url }) => {
  await open(page, url, 'stepping');
  await until('the first trace', async () => (await stepCount(page)) > 0);
  await page.check('#step-mode');
  assert.equal(await page.locator('#step-svg circle.ring').count(), 1);
  await page.click('#step-next');
  await until('step 1', async () => (await page.locator('#step-math').innerText()).includes('p₂ = p₁ + d(p₁)·r̂'));
  await shot(page, 'stepping-steps');
  await page.click('#step-next');
  const math = await page.locator('#step-math').innerText();
  assert.match(math, /p₂ = \(/);
  assert.match(math, /p₃ = p₂ \+ d\(p₂\)·r̂/);
  assert.equal(await page.locator('#step-svg circle.ring').count(), 1);
  await page.click('#step-method button[data-value=fixed]');
  await until('fixed steps', async () => (await page.locator('#step-math').innerText()).includes('s·r̂'));
});

test('scene: the ray-count slider sets the number of rays drawn', async ({ page, url }) => {
  await open(page, url, 'scene');
  await until('the default fan', async () => (await page.locator('#scene-svg g.ray').count()) === 9);
  for (const n of [3, 17]) {
    await page.locator('#scene-rays').fill(String(n));
    await until(`${n} rays`, async () => (await page.locator('#scene-svg g.ray').count()) === n);
  }
  const hits = Number(await page.locator('#scene-n-hit').innerText());
  const dist = Number(await page.locator('#scene-n-dist').innerText());
  const steps = Number(await page.locator('#scene-n-steps').innerText());
  assert.equal(hits + dist + steps, 17);
  await page.locator('#scene-rays').fill('13');
  await until('13 rays', async () => (await page.locator('#scene-svg g.ray').count()) === 13);
  await until('the field background', () => page.locator('#scene-svg .surface').count());
  await shot(page, 'scene');
});

test('scene: a broken scene script shows its error with the line', async ({ page, url }) => {
  await open(page, url, 'scene');
  await until('the default fan', async () => (await page.locator('#scene-svg g.ray').count()) === 9);
  const ta = page.locator('#scene-editor textarea');
  await ta.fill('let a = circle(0.5);\nlet b = circle(-1.0);\na | b\n');
  const box = page.locator('#scene-error');
  await until('the error', () => box.isVisible());
  const text = await box.innerText();
  assert.match(text, /line 2, col \d+/);
  assert.match(text, /r must be positive/);
  assert.equal(await page.locator('#scene-editor .gutter .bad').innerText(), '2');
  // the last good drawing stays
  assert.equal(await page.locator('#scene-svg g.ray').count(), 9);
  await ta.fill('circle(0.8).translate(0.5, 0.2, 0.0) | half_plane([0.0, 1.0], 0.9)\n');
  await until('the error to clear', async () => !(await box.isVisible()));
});

test('scene: a script\'s own view is the panel\'s, and the ray origin moves into it', async ({ page, url }) => {
  await open(page, url, 'scene');
  await until('the default fan', async () => (await page.locator('#scene-svg g.ray').count()) === 9);
  const ta = page.locator('#scene-editor textarea');
  const good = await ta.inputValue();
  await ta.fill('figure(circle(0.5).translate(10.0, 10.0, 0.0)).view([10.0, 10.0], 3.0)\n');
  // the circle (its surface) and the origin handle are in the figure, and rays hit it
  await until('the far circle in view', async () => (await page.locator('#scene-svg .surface').count()) > 0 && (await page.locator('#scene-svg g.ray[data-outcome=hit]').count()) > 0, 15_000);
  const box = await page.locator('#scene-svg').boundingBox();
  const [x, y] = await center(page, '#scene-svg [data-drag=origin]');
  assert.ok(x > box.x && x < box.x + box.width && y > box.y && y < box.y + box.height, 'the origin is in view');
  await ta.fill(good);
  await until('the default view', async () => (await page.locator('#scene-svg g.ray').count()) === 9, 15_000);
  await page.click('#scene-reset');
});

test('scene: a view the explorer cannot show is the script\'s error, and a good script recovers', async ({ page, url }) => {
  await open(page, url, 'scene');
  await until('the default fan', async () => (await page.locator('#scene-svg g.ray').count()) === 9);
  const ta = page.locator('#scene-editor textarea');
  const good = await ta.inputValue();
  const box = page.locator('#scene-error');
  for (const far of ['figure(circle(0.5)).view([20000.0, 0.0], 10.0)\n', 'figure(circle(0.5)).view([0.0, 0.0], 30000.0)\n']) {
    await ta.fill(far);
    await until('the error', () => box.isVisible());
    assert.match(await box.innerText(), /view: the explorer shows views centred within/);
    // the last good drawing stays, rays and field alike
    assert.equal(await page.locator('#scene-svg g.ray').count(), 9);
    await ta.fill(good);
    await until('the error to clear', async () => !(await box.isVisible()));
  }
  // and the panel goes on: a slider still traces
  await page.locator('#scene-rays').fill('3');
  await until('three rays', async () => (await page.locator('#scene-svg g.ray').count()) === 3);
  await page.click('#scene-reset');
});

test('normal: at the largest offset the four probes stay on the figure', async ({ page, url }) => {
  await open(page, url, 'normal');
  await until('the probes', async () => (await page.locator('#normal-svg circle.probe').count()) === 4);
  await page.selectOption('#normal-shape', 'box');
  await page.locator('#normal-eps').fill('0');
  const svg = await page.locator('#normal-svg').boundingBox();
  await until('every probe on the figure', async () => {
    const boxes = await page.locator('#normal-svg circle.probe').evaluateAll((cs) => cs.map((c) => c.getBoundingClientRect().toJSON()));
    return boxes.length === 4 && boxes.every((b) => b.x >= svg.x && b.y >= svg.y && b.x + b.width <= svg.x + svg.width && b.y + b.height <= svg.y + svg.height);
  });
  await page.click('#normal-reset');
});

test('normal: at the top of the circle the normal and every probe stay on the figure', async ({ page, url }) => {
  await open(page, url, 'normal');
  await until('the probes', async () => (await page.locator('#normal-svg circle.probe').count()) === 4);
  // (the point dragged to the circle's top, where the view once ended just above it)
  const p = await center(page, '#normal-point-handle');
  const c = await center(page, '#normal-svg');
  await drag(page, p, [c[0] - 10, c[1] - 400]);
  await until('the point near the top', async () => Math.abs(parseFloat((await page.locator('#nv-normal').innerText()).split(',')[1])) > 0.97);
  const svg = await page.locator('#normal-svg').boundingBox();
  const inside = (b) => b.x >= svg.x && b.y >= svg.y && b.x + b.width <= svg.x + svg.width && b.y + b.height <= svg.y + svg.height;
  await until('the arrow, its label and the probes inside', async () => {
    const boxes = await page.locator('#normal-svg circle.probe, #normal-svg g.normal, #normal-svg text').evaluateAll((es) => es.map((e) => e.getBoundingClientRect().toJSON()));
    return boxes.length >= 6 && boxes.every(inside);
  });
  // (and the arrow is an arrow, not a stub)
  const arrow = await page.locator('#normal-svg g.normal').boundingBox();
  assert.ok(arrow.height > 60, `the normal is ${arrow.height} px long`);
  await page.click('#normal-reset');
});

test('normal: dragging the point moves it along the surface', async ({ page, url }) => {
  await open(page, url, 'normal');
  await until('the probes', async () => (await page.locator('#normal-svg circle.probe').count()) === 4);
  const n0 = await page.locator('#nv-normal').innerText();
  const p = await center(page, '#normal-point-handle');
  await drag(page, p, [p[0] - 160, p[1] + 20]);
  await until('a new normal', async () => (await page.locator('#nv-normal').innerText()) !== n0);
  // the point stays on the unit circle: |n| = 1 and the gradient length is 1
  assert.match(await page.locator('#nv-len').innerText(), /^(0\.99|1\.00)/);
  // a large ε spoils the estimate near a corner
  await page.selectOption('#normal-shape', 'box');
  await page.locator('#normal-eps').fill('-0.2');
  await until('a visible error', async () => parseFloat(await page.locator('#nv-error').innerText()) > 1);
  await page.selectOption('#normal-shape', 'unit-circle');
  await page.locator('#normal-eps').fill('-0.92');
  await until('the probes', async () => (await page.locator('#normal-svg circle.probe').count()) === 4);
  await sleep(300);
  await shot(page, 'normal');
});

test('normal: at the circle\'s centre the panel says there is no normal', async ({ page, url }) => {
  await open(page, url, 'normal');
  await until('the probes', async () => (await page.locator('#normal-svg circle.probe').count()) === 4);
  // the view is centred on the circle's centre
  const p = await center(page, '#normal-point-handle');
  await drag(page, p, await center(page, '#normal-svg'));
  await until('no normal', async () => /undefined/.test(await page.locator('#nv-normal').innerText()));
  assert.equal(await page.locator('#nv-error').innerText(), '—');
  assert.equal(await page.locator('#normal-svg .normal').count(), 0, 'no normal arrow is drawn');
  assert.match(await page.locator('#normal-svg').evaluate((e) => e.textContent), /no normal here/);
  // and dragged back out, the normal returns
  await drag(page, await center(page, '#normal-point-handle'), [p[0] + 30, p[1] - 10]);
  await until('a normal', async () => !/undefined/.test(await page.locator('#nv-normal').innerText()));
});

test('keyboard: tabs, toggles and editors', async ({ page, url }) => {
  await open(page, url, 'stepping');
  // the tab list: the open tab is selected and focusable, the arrows move on
  const sel = () => page.evaluate(() => [...document.querySelectorAll('.tabs a')].map((a) => a.getAttribute('aria-selected')));
  assert.deepEqual(await sel(), ['true', 'false', 'false', 'false']);
  await page.focus('.tabs a[data-panel="stepping"]');
  await page.keyboard.press('ArrowRight');
  await until('the scene panel', () => page.evaluate(() => document.body.dataset.panel === 'scene'));
  assert.deepEqual(await sel(), ['false', 'true', 'false', 'false']);
  assert.equal(await page.evaluate(() => document.activeElement.dataset.panel), 'scene');
  await page.keyboard.press('End');
  await until('the 3D panel', () => page.evaluate(() => document.body.dataset.panel === 'render'));
  await page.focus('.tabs a[data-panel="stepping"]');
  await page.keyboard.press(' ');
  await until('the stepping panel', () => page.evaluate(() => document.body.dataset.panel === 'stepping'));
  // toggles say which one is on; the ε slider announces ε
  const pressed = () => page.evaluate(() => [...document.querySelectorAll('#step-method button')].map((b) => b.getAttribute('aria-pressed')));
  assert.deepEqual(await pressed(), ['true', 'false']);
  await page.click('#step-method button[data-value="fixed"]');
  await until('the fixed toggle', async () => (await pressed()).join() === 'false,true');
  await page.click('#step-method button[data-value="sphere"]');
  await page.locator('#step-eps').fill('-2');
  await until('ε announced', async () => (await page.locator('#step-eps').getAttribute('aria-valuetext')) === 'ε = 0.01');
  // a 2D handle: focusable, named, moved by the arrow keys, and still focused
  // after the panel redraws it
  await until('the first trace', async () => (await stepCount(page)) > 0);
  const origin = page.locator('#step-origin-handle');
  assert.equal(await origin.getAttribute('aria-label'), 'ray origin: arrow keys move it');
  const y0 = +(await origin.getAttribute('cy'));
  await origin.focus();
  for (let i = 0; i < 4; i++) await page.keyboard.press('ArrowUp');
  await until('the origin to move up', async () => +(await page.locator('#step-origin-handle').getAttribute('cy')) < y0 - 30);
  await until('the redrawn handle to keep focus', () => page.evaluate(() => document.activeElement.id === 'step-origin-handle'));
  await page.click('#step-reset');
  // an editor: Tab indents, Esc then Tab moves on
  await page.goto(`${url}#scene`);
  await until('the scene panel', () => page.evaluate(() => document.body.dataset.panel === 'scene'));
  const ta = page.locator('#scene-editor textarea');
  await ta.focus();
  const before = await ta.inputValue();
  await page.keyboard.press('Tab');
  assert.equal(await page.evaluate(() => document.activeElement.tagName), 'TEXTAREA');
  assert.notEqual(await ta.inputValue(), before, 'Tab indents');
  // a selection of lines: Tab indents each, and deletes none
  await ta.fill('circle(0.5)\n| circle(0.3)\n| circle(0.2)');
  await ta.focus();
  await page.keyboard.press('Control+A');
  await page.keyboard.press('Tab');
  assert.equal(await ta.inputValue(), '    circle(0.5)\n    | circle(0.3)\n    | circle(0.2)', 'Tab indents every selected line');
  await page.keyboard.press('Escape');
  await page.keyboard.press('Tab');
  assert.notEqual(await page.evaluate(() => document.activeElement.tagName), 'TEXTAREA', 'Esc, then Tab, moves on');
  await ta.fill(before);
});

test('an error\'s caret stays under its column on a long line; a server that does not answer is told', async ({ page, url, errors }) => {
  await open(page, url, 'render');
  await until('a frame', async () => (await canvasStats(page)).frames > 0, 60_000);
  const ta = page.locator('#render-editor textarea');
  const pad = 'sphere(1.0).translate(0.0, 1.0, 0.0).translate(0.0, 0.0, 0.0).translate(0.0, 0.0, 0.0)';
  await ta.fill(`scene(${pad}.material(#{ color: rgb(0.9, 0.1, 0.1), shine: 2.0 }))\n`);
  const src = page.locator('#render-error pre.source');
  await until('the error', () => src.isVisible(), 30_000);
  const [line, caret] = (await src.innerText()).split('\n');
  // the caret's column in the shown line is where `material` stands (the line is
  // shown around it, never wrapped)
  assert.equal(line.slice(caret.indexOf('^'), caret.indexOf('^') + 8), 'material', `${line}\n${caret}`);
  assert.ok(line.startsWith('…') && line.endsWith('…'), line);
  assert.equal(await src.evaluate((e) => getComputedStyle(e).whiteSpace), 'pre');
  // the server stops answering (every request fails): a line says so; it goes once one is answered
  const offline = page.locator('#offline');
  assert.ok(await offline.isHidden());
  await page.route('**/api/**', (route) => route.abort());
  await ta.fill('scene(sphere(1.0))\n');
  await until('the offline line', () => offline.isVisible(), 30_000);
  await page.unroute('**/api/**');
  await ta.fill('scene(sphere(0.9))\n');
  await until('the offline line to go', () => offline.isHidden(), 30_000);
  // (the requests this test made fail are logged as failed resources: not script errors)
  errors.splice(0, errors.length, ...errors.filter((e) => !e.includes('net::ERR_FAILED')));
});

test('3D: a script\'s far camera renders, and the view follows the script back', async ({ page, url }) => {
  await open(page, url, 'render');
  await until('a frame', async () => (await canvasStats(page)).frames > 0, 60_000);
  const ta = page.locator('#render-editor textarea');
  const box = page.locator('#render-error');
  const good = 'scene(sphere(1.0) | plane()).camera(look_at([0.0, 1.5, -4.0], [0.0, 0.5, 0.0], 40.0))\n';
  const far = good.replace('-4.0', '-5000000.0');
  for (const text of [good, far, good]) {
    const n = (await canvasStats(page)).frames;
    await ta.fill(text);
    await until('a frame of it', async () => (await canvasStats(page)).frames > n, 30_000);
    await until('its full frame, or an error', () => settled(page, box), 30_000);
    assert.ok(!(await box.isVisible()), `an error for ${text}: ${await box.innerText()}`);
  }
  // (a frame of the far view may still be on its way when the near one settles:
  // the near camera's picture is what the canvas comes to show)
  await until('the near camera sees the sphere again', async () => (await canvasStats(page)).sd > 10, 30_000);
  // an orbit of the far camera (past the ±1e6 a moved view may go) brings it in,
  // and renders: no refusal
  await ta.fill(far);
  await until('its full frame, or an error', () => settled(page, box), 30_000);
  const n = (await canvasStats(page)).frames;
  const c = await center(page, '#render-canvas');
  await drag(page, c, [c[0] + 60, c[1]], 6);
  await until('a frame of the orbit', async () => (await canvasStats(page)).frames > n, 30_000);
  await until('its full frame, or an error', () => settled(page, box), 30_000);
  assert.ok(!(await box.isVisible()), `an error after orbiting the far camera: ${await box.innerText()}`);
});

test('3D: the preview renders and the canvas is not blank', async ({ page, url }) => {
  await open(page, url, 'render');
  await until('a full frame', async () => (await canvasStats(page)).last === 'full', 60_000);
  const s = await canvasStats(page);
  assert.ok(s.w > 100 && s.h > 50, `canvas ${s.w}x${s.h}`);
  assert.ok(s.sd > 10, `the canvas is blank (mean ${s.mean}, sd ${s.sd})`);
  assert.match(await page.locator('#render-stats').innerText(), /steps\/ray \d/);
  // orbit: a drag re-renders
  const frames = s.frames;
  const c = await center(page, '#render-canvas');
  await drag(page, c, [c[0] + 80, c[1] + 10], 6);
  await until('a new frame', async () => (await canvasStats(page)).frames > frames, 30_000);
  await page.dblclick('#render-canvas');
  await until('a full frame', async () => (await canvasStats(page)).last === 'full', 60_000);
  await shot(page, 'render');
  // the depth and steps views show their scales; the shaded view none
  assert.ok(await page.locator('#render-scale').isHidden(), 'a scale beside the shaded view');
  await page.click('#render-mode button[data-value="depth"]');
  await until('the depth scale', async () => (await page.locator('#render-scale').isVisible()) && (await page.locator('#render-scale').innerText()).includes('at the eye'));
  await page.click('#render-mode button[data-value="steps"]');
  await until('the steps scale', async () => /\d+ \(max steps\)/.test(await page.locator('#render-scale').innerText()));
  await page.click('#render-mode button[data-value="shaded"]');
  await until('no scale', async () => page.locator('#render-scale').isHidden());
});

test('3D: a broken scene shows its line while the last image stays', async ({ page, url }) => {
  await open(page, url, 'render');
  await until('a frame', async () => (await canvasStats(page)).frames > 0, 60_000);
  const ta = page.locator('#render-editor textarea');
  const good = await ta.inputValue();
  await ta.fill('let ball = sphere(1.0);\nlet floor = plane(0.0);\nscene(ball | flor)\n');
  const box = page.locator('#render-error');
  await until('the error', () => box.isVisible(), 20_000);
  assert.match(await box.innerText(), /line 3, col \d+/);
  assert.match(await box.innerText(), /flor/);
  const s = await canvasStats(page);
  assert.ok(s.sd > 10, 'the last good image stays');
  await shot(page, 'render-error');
  // the view still moves while the script is broken: an orbit draws the last
  // good script, and the error stays up
  const before = (await canvasStats(page)).frames;
  const c = await center(page, '#render-canvas');
  await drag(page, c, [c[0] + 120, c[1] + 30]);
  await until('a frame of the new view', async () => (await canvasStats(page)).frames > before, 20_000);
  assert.ok(await box.isVisible(), 'the error stays while the script is broken');
  await ta.fill(good);
  await until('the error to clear', async () => !(await box.isVisible()), 30_000);
});

test('3D: the served file reloads when it changes on disk, and Save writes it', async ({ page, url }) => {
  await open(page, url, 'render');
  await until('a frame', async () => (await canvasStats(page)).frames > 0, 60_000);
  const ta = page.locator('#render-editor textarea');
  const text = readFileSync(sceneFile, 'utf8');
  const changed = text.replace('torus(0.6, 0.15)', 'torus(0.7, 0.12)');
  assert.notEqual(changed, text);
  writeFileSync(sceneFile, changed);
  await until('the reload', async () => (await ta.inputValue()) === changed, 15_000);
  await ta.fill(`${changed}// saved from the browser\n`);
  await page.click('#render-save');
  await until('the save', () => readFileSync(sceneFile, 'utf8').endsWith('// saved from the browser\n'), 10_000);
  await until('a clean state', async () => (await page.locator('#render-save').innerText()) === 'Saved');
  writeFileSync(sceneFile, text);
  await until('the reload', async () => (await ta.inputValue()) === text, 15_000);
});

test('3D: a change of a file the scene imports redraws the frame by itself', async ({ page, url }) => {
  const { ta, text } = await servedEditor(page, url);
  const box = page.locator('#render-error');
  const parts = join(work, 'parts.rhai');
  writeFileSync(parts, 'fn ball() { sphere(1.0) }\n');
  // (written a while ago, as far as its stamp says: a file changed just before a
  // run is told of once anyway, since the run may have read it half-written)
  const past = new Date(Date.now() - 60_000);
  utimesSync(parts, past, past);
  try {
    // (an unsaved edit of the served file: it imports from beside it all the same)
    await ta.fill('import "parts" as parts;\nscene(parts::ball() | plane())\n');
    await until('the importing scene', async () => (await settled(page, box)) && !(await box.isVisible()), 60_000);
    await sleep(500);
    const before = await canvasStats(page);
    // nothing on the page changes: only the imported file
    writeFileSync(parts, 'fn ball() { sphere(1.6) }\n');
    await until('a frame of its new shape', async () => (await canvasStats(page)).frames > before.frames, 20_000);
    await until('the full frame', () => settled(page, box), 60_000);
    assert.notEqual((await canvasStats(page)).mean, before.mean, 'the frame is drawn from the new file');
    // and an error there shows the same way
    writeFileSync(parts, 'fn ball() { sphere(-1.0) }\n');
    await until('the error in the imported file', async () => /parts\.rhai/.test(await box.innerText()), 20_000);
  } finally {
    await ta.fill(text);
    rmSync(parts, { force: true });
  }
});

test('scene: a served figure redraws by itself when a file it imports changes', async ({ page }) => {
  // (a server of its own, serving a 2D figure: its panel is the served file's)
  const dir = mkdtempSync(join(tmpdir(), 'sdfray-figure-'));
  const parts = join(dir, 'disc.rhai');
  writeFileSync(parts, 'fn disc() { circle(0.5) }\n');
  const past = new Date(Date.now() - 60_000);
  utimesSync(parts, past, past);
  writeFileSync(join(dir, 'figure.rhai'), 'import "disc" as d;\nfigure(d::disc())\n');
  let proc = null;
  try {
    const url2 = await spawnServer(join(dir, 'figure.rhai'), (p) => { proc = p; });
    await open(page, url2, 'scene');
    // (the rays as drawn: their outcomes and paths)
    const rays = () => page.locator('#scene-svg g.ray').evaluateAll((gs) => gs.map((g) => g.outerHTML).join(''));
    await until('rays that hit the disc', async () => (await page.locator('#scene-svg g.ray[data-outcome=hit]').count()) > 0, 20_000);
    await sleep(500);
    const before = await rays();
    // the disc shrinks, in the imported file only: the same rays march otherwise
    writeFileSync(parts, 'fn disc() { circle(0.2) }\n');
    await until('the rays drawn anew', async () => (await rays()) !== before, 20_000);
  } finally {
    if (proc && proc.exitCode === null) proc.kill('SIGTERM');
    rmSync(dir, { recursive: true, force: true });
  }
});

test('3D: a save over a change on disk is refused, and a standard scene is an unsaved edit', async ({ page, url }) => {
  const { ta, save, text } = await servedEditor(page, url);
  // unsaved edits here, then someone else changes the file
  await ta.fill(`${text}// mine\n`);
  await until('the unsaved state', async () => (await save.innerText()) === 'Save');
  const theirs = `${text}// theirs\n`;
  writeFileSync(sceneFile, theirs);
  await until('the banner', async () => /changed on disk/.test(await page.locator('#render-banner').innerText()), 15_000);
  assert.equal(await ta.inputValue(), `${text}// mine\n`, 'unsaved edits are kept');
  // saving now would lose their change: refused, and the file keeps it
  await save.click();
  await until('the refusal', async () => /Not saved/.test(await page.locator('#render-banner').innerText()), 20_000);
  assert.equal(readFileSync(sceneFile, 'utf8'), theirs);
  // loading it takes their text, clean
  await page.locator('#render-banner button', { hasText: 'Load' }).first().click();
  await until('their text', async () => (await ta.inputValue()) === theirs, 10_000);
  await until('a clean state', async () => (await save.innerText()) === 'Saved');
  // a standard scene in the served file's editor is an unsaved change
  await page.selectOption('#render-start', 'sphere');
  await until('the unsaved state', async () => (await save.innerText()) === 'Save');
  // replacing unsaved edits asks first: declined, they stay
  const edited = await ta.inputValue();
  const declined = new Promise((ok) => page.once('dialog', (d) => { d.dismiss(); ok(); }));
  await page.selectOption('#render-start', '@served');
  assert.equal(await Promise.race([declined.then(() => 'asked'), sleep(5000).then(() => 'no dialog')]), 'asked');
  assert.equal(await ta.inputValue(), edited, 'declined: the edits stay');
  assert.equal(await page.locator('#render-start').inputValue(), 'sphere');
  page.once('dialog', (d) => d.accept());
  await page.selectOption('#render-start', '@served');
  await until('a clean state', async () => (await save.innerText()) === 'Saved');
  writeFileSync(sceneFile, text);
  await until('the reload', async () => (await ta.inputValue()) === text, 15_000);
});

test('3D: a deleted served file stays unsaved, and Save writes it back', async ({ page, url }) => {
  const { ta, save, text } = await servedEditor(page, url);
  rmSync(sceneFile);
  try {
    await until('the banner', async () => /cannot read/.test(await page.locator('#render-banner').innerText()), 15_000);
    // nothing on disk holds the editor's text: it is unsaved
    await until('the unsaved state', async () => (await save.innerText()) === 'Save');
    await save.click();
    await until('the file back', () => { try { return readFileSync(sceneFile, 'utf8') === text; } catch { return false; } }, 10_000);
    await until('a clean state', async () => (await save.innerText()) === 'Saved');
  } finally {
    // (the later tests need the file, whatever happened here)
    try { readFileSync(sceneFile); } catch { writeFileSync(sceneFile, text); }
  }
});

test('3D: edits put back to the file\'s new text are clean, and the next save goes through', async ({ page, url }) => {
  const { ta, save, text } = await servedEditor(page, url);
  const banner = page.locator('#render-banner');
  await ta.fill(`${text}// mine\n`);
  const theirs = `${text}// theirs\n`;
  writeFileSync(sceneFile, theirs);
  await until('the banner', async () => /changed on disk/.test(await banner.innerText()), 15_000);
  // Ctrl+S from the preview, not the editor, saves too: refused here
  await page.focus('#render-canvas');
  await page.keyboard.press('Control+s');
  await until('the refusal', async () => /Not saved/.test(await banner.innerText()), 20_000);
  // the editor edited by hand into their text: clean, the warning gone
  await ta.fill(theirs);
  await until('a clean state', async () => (await save.innerText()) === 'Saved' && (await banner.isHidden()));
  // and a save of a new edit is not refused
  await ta.fill(`${theirs}// and mine\n`);
  await until('the unsaved state', async () => (await save.innerText()) === 'Save');
  await page.focus('#render-canvas');
  await page.keyboard.press('Control+s');
  await until('the save', () => readFileSync(sceneFile, 'utf8') === `${theirs}// and mine\n`, 10_000);
  await until('a clean state', async () => (await save.innerText()) === 'Saved');
  writeFileSync(sceneFile, text);
  await until('the reload', async () => (await ta.inputValue()) === text, 15_000);
});

test('3D: a standard scene picked right after a keystroke is the one drawn', async ({ page, url }) => {
  await open(page, url, 'render');
  await until('a frame', async () => (await canvasStats(page)).frames > 0, 60_000);
  const ta = page.locator('#render-editor textarea');
  const sent = [];
  page.on('request', (r) => { if (r.url().endsWith('/api/render')) sent.push(JSON.parse(r.postData()).script); });
  await ta.click();
  await page.keyboard.press('End');
  await page.keyboard.type(' ');
  page.once('dialog', (d) => d.accept());
  await page.selectOption('#render-start', 'sphere');
  const sphere = await ta.inputValue();
  // past the editor's wait before it takes a keystroke (300 ms), and a frame after it
  await sleep(800);
  await until('a full frame', () => settled(page, page.locator('#render-error')), 30_000);
  assert.equal(await ta.inputValue(), sphere, 'the editor keeps the picked scene');
  assert.equal(sent.at(-1), sphere, 'the last frame asked for is the picked scene');
  // a scene picked after the editor was scrolled sideways shows from its start
  await ta.evaluate((t) => { t.value += `\n// ${'x'.repeat(400)}`; t.scrollLeft = 200; });
  assert.ok(await ta.evaluate((t) => t.scrollLeft) > 0, 'the editor scrolls sideways');
  page.once('dialog', (d) => d.accept());
  await page.selectOption('#render-start', 'twist');
  assert.equal(await ta.evaluate((t) => t.scrollLeft), 0, 'the picked scene is scrolled back to its start');
  page.once('dialog', (d) => d.accept());
  await page.selectOption('#render-start', '@served');
  await until('a clean state', async () => (await page.locator('#render-save').innerText()) === 'Saved');
});

test('3D: a pan stops where the view would leave the range a request may carry', async ({ page, url }) => {
  await open(page, url, 'render');
  await until('a frame', async () => (await canvasStats(page)).frames > 0, 60_000);
  const c = await center(page, '#render-canvas');
  await page.mouse.move(c[0], c[1]);
  for (let i = 0; i < 90; i++) await page.mouse.wheel(0, 200);
  await until('the far view drawn', () => settled(page, page.locator('#render-error')), 30_000);
  const before = (await canvasStats(page)).frames;
  // each drag pans about 10⁵ at the far limit: far more than enough to reach 10⁶
  for (let i = 0; i < 20; i++) {
    await page.mouse.move(c[0] - 300, c[1]);
    await page.mouse.down({ button: 'right' });
    await page.mouse.move(c[0] + 300, c[1], { steps: 3 });
    await page.mouse.up({ button: 'right' });
  }
  const box = page.locator('#render-error');
  await until('its full frame, or an error', () => settled(page, box), 30_000);
  assert.ok(!(await box.isVisible()), `no error after the pans: ${await box.innerText()}`);
  // (the pans that stayed in range did move the view)
  assert.ok((await canvasStats(page)).frames > before, 'the pans drew no new frame');
  await page.dblclick('#render-canvas');
});

test('3D: a steep field, and a camera inside a shape, say so beside the stats', async ({ page, url }) => {
  await open(page, url, 'render');
  await until('a frame', async () => (await canvasStats(page)).frames > 0, 60_000);
  const stats = page.locator('#render-stats');
  assert.ok(!/steep/.test(await stats.innerText()), 'the showcase is not steep');
  const ta = page.locator('#render-editor textarea');
  const good = await ta.inputValue();
  await ta.fill('plane([0, 1, 0], 0.0) | sphere(1.0).scale_xyz([1, 1, 0.001])\n');
  await until('the warning', async () => /steep part/.test(await stats.innerText()), 30_000);
  // at the line of the call that made it steep
  assert.match(await stats.innerText(), /line 1: steep part/);
  assert.equal(await page.locator('#render-editor .gutter .warned').innerText(), '1');
  await ta.fill(good);
  await until('the warning to go', async () => !/steep part/.test(await stats.innerText()), 30_000);
  // and what else `sdfray render` warns about: here a camera inside a shape
  await ta.fill('scene(sphere(5.0) | plane()).camera(look_at([0.0, 1.0, 0.0], [0.0, 1.0, 3.0], 40.0))\n');
  await until('the camera warning', async () => /the camera is inside a shape/.test(await stats.innerText()), 30_000);
  const title = await page.locator('#render-stats .warning').getAttribute('title');
  assert.match(title, /every ray hits where it starts/);
  // at the line of its `.camera(..)`, marked in the gutter too
  await ta.fill('let s = scene(sphere(5.0) | plane());\ns.camera(look_at([0.0, 1.0, 0.0], [0.0, 1.0, 3.0], 40.0))\n');
  await until('the camera warning at line 2', async () => /line 2: the camera is inside a shape/.test(await stats.innerText()), 30_000);
  assert.equal(await page.locator('#render-editor .gutter .warned').innerText(), '2');
  await ta.fill(good);
  await until('that warning to go', async () => !/camera is inside/.test(await stats.innerText()), 30_000);
  assert.equal(await page.locator('#render-editor .gutter .warned').count(), 0);
});

test('3D: zooming stops at a near and a far limit, and comes back', async ({ page, url }) => {
  await open(page, url, 'render');
  await until('a frame', async () => (await canvasStats(page)).frames > 0, 60_000);
  const c = await center(page, '#render-canvas');
  await page.mouse.move(c[0], c[1]);
  const box = page.locator('#render-error');
  for (const dy of [200, -200]) {
    // far past either limit (each notch scales the distance by e^0.3)
    for (let i = 0; i < 90; i++) await page.mouse.wheel(0, dy);
    const n = (await canvasStats(page)).frames;
    await until('a frame at the limit', async () => (await canvasStats(page)).frames > n, 20_000);
    await until('its full frame, or an error', () => settled(page, box), 20_000);
    assert.ok(!(await box.isVisible()), `no error at the ${dy > 0 ? 'far' : 'near'} limit: ${await box.innerText()}`);
  }
  // and back out from the near limit: the view still zooms
  const n = (await canvasStats(page)).frames;
  for (let i = 0; i < 5; i++) await page.mouse.wheel(0, 200);
  await until('a frame', async () => (await canvasStats(page)).frames > n, 20_000);
  assert.ok(!(await box.isVisible()));
});

test('3D: the keyboard orbits, zooms and resets the view', async ({ page, url }) => {
  await open(page, url, 'render');
  await until('a frame', async () => (await canvasStats(page)).frames > 0, 60_000);
  await page.focus('#render-canvas');
  for (const key of ['ArrowLeft', 'Shift+ArrowUp', '+', '-', '0']) {
    const n = (await canvasStats(page)).frames;
    await page.keyboard.press(key);
    await until(`a frame after ${key}`, async () => (await canvasStats(page)).frames > n, 30_000);
  }
  assert.ok(!(await page.locator('#render-error').isVisible()));
});

test('3D: on a phone the preview comes before its editor', async ({ page, url }) => {
  await page.setViewportSize({ width: 375, height: 667 });
  await open(page, url, 'render');
  await until('a frame', async () => (await canvasStats(page)).frames > 0, 60_000);
  const top = (sel) => page.locator(sel).boundingBox().then((b) => b.y);
  assert.ok((await top('#render-canvas')) < (await top('#render-editor')), 'the preview is above the editor');
  assert.ok((await top('#render-canvas')) < 667, 'the preview starts on the first screen');
  // nothing is wider than the screen
  assert.ok(await page.evaluate(() => document.documentElement.scrollWidth <= 375 + 1));
  // the Normal figure leaves its four values to the readout (they would overlap)
  await page.goto(`${url}#normal`);
  await until('the probes', async () => (await page.locator('#normal-svg circle.probe').count()) === 4);
  assert.equal(await page.locator('#normal-svg').evaluate((e) => e.textContent.includes('d(p+εx) =')), false);
  assert.match(await page.locator('#nv-left').innerText(), /\d/);
});

test('3D: leaving the page with unsaved edits asks first', async ({ page, url }) => {
  await open(page, url, 'render');
  await until('a frame', async () => (await canvasStats(page)).frames > 0, 60_000);
  await page.locator('#render-editor textarea').click();
  await page.keyboard.press('End');
  await page.keyboard.type(' // unsaved');
  await until('the unsaved state', async () => (await page.locator('#render-save').innerText()) === 'Save');
  const asked = new Promise((ok) => page.once('dialog', (d) => { ok(d.type()); d.accept(); }));
  await page.close({ runBeforeUnload: true });
  assert.equal(await Promise.race([asked, sleep(5000).then(() => 'no dialog')]), 'beforeunload');
});

// ---- run --------------------------------------------------------------------------------

let passed = 0, failed = 0;
try {
  const url = await startServer();
  context = await chromium.launchPersistentContext(join(work, 'profile'), {
    executablePath: CHROMIUM,
    headless: true,
    args: [
      '--headless', '--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--no-first-run',
    ],
    viewport: { width: 1360, height: 860 },
    deviceScaleFactor: 1,
  });
  for (const t of tests) {
    const page = await context.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    // (an answer a test asks for, a superseded 409 or a refused script's 422, is
    // logged by Chromium as a failed resource: that is not a script error; any
    // other failed resource, a 404 or a 500, is)
    page.on('console', (m) => {
      if (m.type() === 'error' && !/status of (409|422)\b/.test(m.text())) errors.push(m.text());
    });
    const t0 = Date.now();
    try {
      await t.fn({ page, url, errors });
      // every test, not only the first, ends without an uncaught error or a logged one
      assert.deepEqual(errors, [], `script errors on the page: ${JSON.stringify(errors)}`);
      passed++;
      console.log(`ok   ${t.name} (${Date.now() - t0} ms)`);
    } catch (e) {
      failed++;
      console.log(`FAIL ${t.name} (${Date.now() - t0} ms)\n     ${String(e && e.stack || e).split('\n').slice(0, 4).join('\n     ')}`);
    }
    await page.close();
  }
} catch (e) {
  failed++;
  console.log(`FAIL setup\n     ${e && e.message}`);
} finally {
  clearTimeout(watchdog);
  await cleanup();
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
