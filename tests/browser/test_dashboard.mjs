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
//   5. two different jobs side by side (#/job/A/B): both heads, two sets of lines, and the
//      summary's iteration counts equal the daemon's stored results for each;
//   6. the CSV download arrives with a time column;
//   7. every request the page made went to the daemon (the page works offline), and no script
//      error happened.
// Screenshots go to $LANDOPT_TEST_TMP. Prints "N passed, N failed".
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { SRC, TMP, check, assert, finish, startDaemonAndBrowser } from './lib.mjs';

// The skier job of step 4: coarse, so the test stays well under a minute.
const SKIER_NODES = Number(process.env.LANDOPT_TEST_SKIER_NODES || 16);
const SKIER_MAX_ITER = Number(process.env.LANDOPT_TEST_SKIER_MAX_ITER || 300);

const { daemon, url, context, page, consoleErrors } = await startDaemonAndBrowser();
// the dashboard works offline: every request goes to the daemon (no CDN, no fonts from outside)
const foreign = [];
page.on('request', (r) => {
  const u = r.url();
  if (!u.startsWith(url + '/') && !u.startsWith('blob:') && !u.startsWith('data:')) foreign.push(u);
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
    assert(dl.join(',') === 'json,csv', `download buttons (a selftest has no OpenSim files): ${dl}`);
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
    // the quasi-static moments are drawn in their net moment's panel, not in panels of their own
    const momentLegend = await page.$$eval('#fig-moments .u-legend .u-series .u-label', (els) => els.map((e) => e.textContent));
    assert(momentLegend.some((l) => /quasi-static/.test(l)), `moment legends ${momentLegend}`);
    assert((await count('#fig-moments .uplot')) === 3, `moment panels ${await count('#fig-moments .uplot')}`);
    assert((await count('#fig-cop .uplot')) === 2, `centre-of-pressure panels ${await count('#fig-cop .uplot')}`);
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

  await check('two different jobs side by side: both heads, and each column shows its own result', async () => {
    assert(skierJob, 'no skier job');
    // a second, different skier job through the API: 8 nodes, stopped after 12 iterations
    const post = await fetch(url + '/processes/track/execution', {
      method: 'POST',
      headers: { 'content-type': 'application/json' },
      body: JSON.stringify({ inputs: { grid: { t0: -0.1, t1: 0.06, nodes: 8 }, solver: { max_iter: 12 } } }),
    });
    assert(post.status === 201 || post.status === 200, `submit: ${post.status}`);
    const other = (await post.json()).jobID;
    const t0 = Date.now();
    let st;
    do {
      await new Promise((r) => setTimeout(r, 200));
      st = await (await fetch(url + `/jobs/${encodeURIComponent(other)}`)).json();
    } while (!['successful', 'failed', 'dismissed'].includes(st.status) && Date.now() - t0 < 120000);
    assert(st.status === 'failed' || st.status === 'successful', `second job ${st.status}`);
    // the oracle: each job's iteration count as the daemon stores it
    const iters = [];
    for (const id of [skierJob, other]) {
      const r = await (await fetch(url + `/jobs/${encodeURIComponent(id)}/results`)).json();
      iters.push(String(r.summary && r.summary.iterations));
    }
    assert(iters[0] !== iters[1], `the two jobs should differ in iterations: ${iters}`);
    await page.goto(url + `/#/job/${encodeURIComponent(skierJob)}/${encodeURIComponent(other)}`);
    await page.waitForFunction(() => document.getElementById('view').dataset.figures === 'ready', null, { timeout: 20000 });
    const heads = await page.$$eval('.heads .job-head .mono', (els) => els.map((e) => e.textContent));
    assert(heads.length === 2 && heads[0] === skierJob && heads[1] === other, `heads ${heads}`);
    const legend = await page.$$eval('#fig-acl .u-legend .u-series .u-label', (els) => els.map((e) => e.textContent));
    assert(legend.length >= 5, `ACL legend with two runs: ${legend}`); // t + 2 sides x 2 runs
    const row = await page.$$eval('table.summary tbody tr', (trs) => {
      const tr = trs.find((t) => t.querySelector('th').textContent === 'IPOPT iterations');
      return tr ? [...tr.querySelectorAll('td')].map((td) => td.textContent) : null;
    });
    assert(row && row.length === 2 && row[0] === iters[0] && row[1] === iters[1], `summary iterations ${row}, daemon ${iters}`);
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

  await check('every request went to the daemon (works offline)', async () => {
    assert(foreign.length === 0, foreign.join('\n'));
  });

  await check('no script errors in the page', async () => {
    assert(consoleErrors.length === 0, consoleErrors.join('\n'));
  });
} finally {
  await context.close();
  await daemon.stop();
}
finish();
