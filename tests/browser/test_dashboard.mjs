// test_dashboard.mjs: the web dashboard in headless Chromium against a real landoptd.
//
// Starts landoptd (loopback, free port, temporary data dir, one worker) serving the built
// dashboard, drives Debian's chromium with playwright-core and checks what a person would see:
//   1. the job list loads and the daemon reports itself up;
//   2. the submit form sends a selftest job; the job page shows its state and a progress bar
//      that reaches 100 % (live, through the event stream), then plots and the download buttons;
//   3. an invalid job (grid nodes 1) shows the daemon's error and marks the field it points at;
//   4. a coarse skier job (track, the reference landing uploaded as a CSV file through the form)
//      shows live progress and IPOPT iterations, then ends with the paper's figures drawn:
//      ACL force, angles, moments, the 16 activations, snow forces, and the stick figure
//      canvas with ink on it (the coarse solve may stop at its iteration limit: its result is
//      still drawn); the job list shows the jobs in their final states;
//   5. two jobs side by side (#/job/A/B) draw two sets of lines;
//   6. the CSV download arrives with a time column.
// Screenshots go to $LANDOPT_TEST_TMP. Prints "N passed, N failed".
import { spawn } from 'node:child_process';
import { mkdirSync, mkdtempSync, rmSync, createWriteStream, readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { createServer } from 'node:net';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const SRC = process.env.LANDOPT_SOURCE_DIR || resolve(here, '..', '..');
const BUILD = process.env.LANDOPT_BUILD_DIR;
const TMP = process.env.LANDOPT_TEST_TMP || mkdtempSync('/tmp/landopt-browser-');
if (!BUILD) {
  console.error('LANDOPT_BUILD_DIR is not set');
  process.exit(1);
}
rmSync(TMP, { recursive: true, force: true });
mkdirSync(TMP, { recursive: true });
const require = createRequire(join(SRC, 'clients', 'web', 'package.json'));
const { chromium } = require('playwright-core');

// The skier job of step 4: coarse, so the test stays well under a minute.
const SKIER_NODES = Number(process.env.LANDOPT_TEST_SKIER_NODES || 16);
const SKIER_MAX_ITER = Number(process.env.LANDOPT_TEST_SKIER_MAX_ITER || 300);

let passed = 0;
let failed = 0;
async function check(what, fn) {
  try {
    await fn();
    passed++;
    console.log(`ok    ${what}`);
  } catch (e) {
    failed++;
    console.log(`FAIL  ${what}\n      ${String((e && e.stack) || e).split('\n').slice(0, 4).join('\n      ')}`);
  }
}
function assert(cond, msg) {
  if (!cond) throw new Error(msg || 'assertion failed');
}

function freePort() {
  return new Promise((res, rej) => {
    const s = createServer();
    s.unref();
    s.on('error', rej);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => res(port));
    });
  });
}

async function startDaemon() {
  const port = await freePort();
  const data = join(TMP, 'data');
  mkdirSync(data, { recursive: true });
  const log = createWriteStream(join(TMP, 'landoptd.log'));
  const p = spawn(join(BUILD, 'server', 'landoptd'),
    ['--host', '127.0.0.1', '--port', String(port), '--data', data, '--workers', '1'],
    { stdio: ['ignore', 'pipe', 'pipe'] });
  p.stdout.pipe(log);
  p.stderr.pipe(log);
  const url = `http://127.0.0.1:${port}`;
  for (let i = 0; i < 200; i++) {
    try {
      const r = await fetch(url + '/readyz');
      if (r.ok) return { p, url };
    } catch (e) {
      /* not yet */
    }
    if (p.exitCode !== null) break;
    await new Promise((r) => setTimeout(r, 100));
  }
  p.kill('SIGKILL');
  throw new Error('landoptd did not become ready:\n' + readFileSync(join(TMP, 'landoptd.log'), 'utf8'));
}

const { p: daemon, url } = await startDaemon();
function stopDaemon() {
  return new Promise((r) => {
    if (daemon.exitCode !== null) return r();
    const t = setTimeout(() => {
      daemon.kill('SIGKILL');
      r();
    }, 20000);
    daemon.on('exit', () => {
      clearTimeout(t);
      r();
    });
    daemon.kill('SIGTERM');
  });
}
let context;
try {
  context = await chromium.launchPersistentContext(join(TMP, 'chromium-profile'), {
    executablePath: process.env.LANDOPT_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    viewport: { width: 1400, height: 1000 },
    acceptDownloads: true,
  });
} catch (e) {
  await stopDaemon();
  throw e;
}
const page = context.pages()[0] || (await context.newPage());
const consoleErrors = [];
page.on('pageerror', (e) => consoleErrors.push(String(e)));
page.on('console', (m) => {
  // the 422 of the invalid job is logged by Chromium itself; that is the daemon's answer
  if (m.type() === 'error' && !/Failed to load resource/.test(m.text())) consoleErrors.push(m.text());
});

// Fraction of canvas pixels that are not background (the stick figure has ink on it).
async function canvasInk(sel) {
  return page.$eval(sel, (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let ink = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && (d[i] < 160 || d[i + 1] < 160)) ink++;
    return ink / (c.width * c.height);
  });
}

let selftestJob = null;
let skierJob = null;
let skierFinal = null;
try {
  await check('the job list loads and the daemon is up', async () => {
    await page.goto(url + '/');
    await page.waitForSelector('table.jobs');
    await page.waitForFunction(() => document.getElementById('daemon').textContent === 'daemon up', null, { timeout: 5000 });
    assert((await page.title()).includes('landopt'), 'title');
  });

  await check('the form submits a selftest job and the job page follows it to 100 %', async () => {
    await page.goto(url + '/#/submit');
    await page.waitForSelector('#process option[value=selftest]', { state: 'attached' });
    await page.selectOption('#process', 'selftest');
    await page.click('#submit-job');
    await page.waitForURL(/#\/job\//, { timeout: 10000 });
    selftestJob = decodeURIComponent(page.url().split('#/job/')[1]);
    assert(selftestJob, 'job id in the URL');
    await page.waitForSelector('.job-head .badge.st-successful', { timeout: 60000 });
    const v = await page.$eval('.job-head .progress', (e) => e.getAttribute('aria-valuenow'));
    assert(v === '100', `progress ${v}`);
    await page.waitForFunction(() => document.getElementById('view').dataset.figures === 'ready', null, { timeout: 20000 });
    const panels = await page.$$eval('#fig-series .uplot', (els) => els.length);
    assert(panels >= 2, `series panels: ${panels}`);
    const dl = await page.$$eval('.job-head .dl', (els) => els.map((e) => e.dataset.format));
    assert(dl.join(',') === 'json,csv,sto', `download buttons: ${dl}`);
    await page.screenshot({ path: join(TMP, 'selftest-job.png'), fullPage: true });
  });

  await check('an invalid job shows the daemon error and marks the field', async () => {
    await page.goto(url + '/#/submit');
    await page.waitForSelector('#process option[value=track]', { state: 'attached' });
    await page.selectOption('#process', 'track');
    await page.fill('input[name=nodes]', '1');
    await page.click('#submit-job');
    await page.waitForSelector('#submit-msg .error', { timeout: 10000 });
    const text = await page.textContent('#submit-msg .error');
    assert(/422/.test(text) && text.includes('/inputs/grid/nodes'), text);
    const marked = await page.$eval('label[data-pointer="/inputs/grid/nodes"]', (e) => e.classList.contains('invalid'));
    assert(marked, 'the nodes field is not marked');
    assert(page.url().endsWith('#/submit'), 'stayed on the form');
  });

  await check(`a coarse skier job (track, uploaded CSV, ${SKIER_NODES} nodes) runs live and draws the paper's figures and the stick figure`, async () => {
    await page.goto(url + '/#/submit');
    await page.waitForSelector('#process option[value=track]', { state: 'attached' });
    await page.selectOption('#process', 'track');
    // the tracking data as an uploaded file (the form reads it and sends it inline as CSV)
    await page.check('input[name=source][value=file]');
    await page.setInputFiles('#file', join(SRC, 'data', 'reference_landing.csv'));
    await page.fill('input[name=nodes]', String(SKIER_NODES));
    await page.fill('input[name=max_iter]', String(SKIER_MAX_ITER));
    await page.click('#submit-job');
    await page.waitForURL(/#\/job\//, { timeout: 10000 });
    skierJob = decodeURIComponent(page.url().split('#/job/')[1]);
    // while it runs: state and progress update live
    // while it runs: progress and the IPOPT iteration arrive live through the event stream
    // (status documents carry no iteration), and the convergence plot grows
    await page.waitForFunction(() => {
      const p = document.querySelector('.job-head .progress');
      const m = document.querySelector('.job-msg');
      return p && Number(p.getAttribute('aria-valuenow')) > 0 && m && /iteration \d+/.test(m.textContent);
    }, null, { timeout: 60000 });
    await page.waitForSelector('#conv .uplot', { timeout: 20000 });
    await page.screenshot({ path: join(TMP, 'skier-running.png') });
    await page.waitForSelector('.job-head .badge.st-successful, .job-head .badge.st-failed', { timeout: 240000 });
    // a coarse grid with few iterations may stop short of convergence (status failed, result
    // status not_converged): its result is still there, and that is what the figures show
    const badge = await page.textContent('.job-head .badge');
    const msg = await page.textContent('.job-msg');
    skierFinal = badge;
    console.log(`      skier job ${skierJob}: ${badge}, ${msg}`);
    assert(badge === 'successful' || /not_converged|acceptable/.test(msg), `job ended ${badge}: ${msg}`);
    await page.waitForFunction(() => document.getElementById('view').dataset.figures === 'ready', null, { timeout: 20000 });
    const count = (sel) => page.$$eval(sel, (els) => els.length);
    assert((await count('#fig-acl .uplot')) === 1, 'ACL figure');
    assert((await count('#fig-angles .uplot')) >= 4, `angle panels ${await count('#fig-angles .uplot')}`);
    assert((await count('#fig-moments .uplot')) >= 3, `moment panels ${await count('#fig-moments .uplot')}`);
    assert((await count('#fig-activations .uplot')) === 16, `activation panels ${await count('#fig-activations .uplot')}`);
    assert((await count('#fig-snow .uplot')) >= 1, 'snow panels');
    // the ACL panel has both knees in its legend
    const legend = await page.$$eval('#fig-acl .u-legend .u-series .u-label', (els) => els.map((e) => e.textContent));
    assert(legend.includes('R') && legend.includes('L'), `ACL legend ${legend}`);
    const ink = await canvasInk('canvas.stick');
    assert(ink > 0.002, `stick canvas ink ${ink}`);
    // the animation advances the time label
    const t0 = await page.textContent('.stick-time');
    await page.click('.stick-controls .play');
    await page.waitForTimeout(600);
    await page.click('.stick-controls .play');
    const t1 = await page.textContent('.stick-time');
    assert(t0 !== t1, `stick time did not move: ${t0}`);
    await page.screenshot({ path: join(TMP, 'skier-job.png'), fullPage: true });
    await page.locator('#fig-stick').screenshot({ path: join(TMP, 'skier-stick.png') });
  });

  await check('the job list shows the jobs in their final states', async () => {
    await page.goto(url + '/#/');
    assert(selftestJob && skierJob, 'a job id is missing (an earlier case failed)');
    let row = `tr[data-job="${selftestJob}"]`;
    await page.waitForSelector(`${row} .badge.st-successful`, { timeout: 10000 });
    const v = await page.$eval(`${row} .progress`, (e) => e.getAttribute('aria-valuenow'));
    assert(v === '100', `selftest progress ${v}`);
    row = `tr[data-job="${skierJob}"]`;
    await page.waitForSelector(`${row} .badge.st-${skierFinal}`, { timeout: 10000 });
    const n = await page.$$eval('table.jobs tbody tr', (els) => els.length);
    assert(n === 2, `rows ${n}: the selftest and the skier job (the invalid one is not stored)`);
    await page.screenshot({ path: join(TMP, 'job-list.png') });
  });

  await check('two jobs side by side draw two sets of lines', async () => {
    assert(skierJob, 'no skier job');
    await page.goto(url + `/#/job/${encodeURIComponent(skierJob)}/${encodeURIComponent(skierJob)}`);
    await page.waitForFunction(() => document.getElementById('view').dataset.figures === 'ready', null, { timeout: 20000 });
    const heads = await page.$$eval('.heads .job-head', (els) => els.length);
    assert(heads === 2, `heads ${heads}`);
    const legend = await page.$$eval('#fig-acl .u-legend .u-series .u-label', (els) => els.map((e) => e.textContent));
    assert(legend.length >= 5, `ACL legend with two runs: ${legend}`); // t + 2 sides x 2 runs
    await page.screenshot({ path: join(TMP, 'compare.png'), fullPage: true });
  });

  await check('the CSV download arrives with a time column', async () => {
    assert(skierJob, 'no skier job');
    await page.goto(url + `/#/job/${encodeURIComponent(skierJob)}`);
    await page.waitForSelector('.job-head .dl[data-format=csv]');
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('.job-head .dl[data-format=csv]')]);
    const path = join(TMP, 'download.csv');
    await download.saveAs(path);
    const head = readFileSync(path, 'utf8').split('\n')[0];
    assert(head.startsWith('time,') && head.includes('knee_r/F_acl_bw'), head.slice(0, 120));
  });

  await check('no script errors in the page', async () => {
    assert(consoleErrors.length === 0, consoleErrors.join('\n'));
  });
} finally {
  await context.close();
  await stopDaemon();
}
console.log(`screenshots in ${TMP}`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
