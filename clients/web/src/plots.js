// plots.js: the paper's figures from result documents (api/FORMATS.md), drawn with uPlot.
//
// A figure is a set of panels; a panel plots one quantity over time for one or two results
// ("runs": the baseline solid, the ACL-minimised dashed), the right side red and the left blue.
// Series are found by name in result.series: knee_r/F_acl_bw, angle/<signal>_deg,
// moment/<joint>_nm_per_kg (and its _quasistatic_ part), a/<muscle>,
// snow/<r|l|total>_<normal|tangential>_bw, snow/<r|l>_<cop_ahead_of_ankle|knee_ahead_of_cop>_m,
// knee_<r|l>/<Fax|Fap|Ftf|Flig|F_acl>_bw. Time is result.time [s], touchdown at 0; every
// panel marks touchdown and the ACL window (0 .. 50 ms, the paper's J_acl interval).

const SIDE_COLOR = { r: '#d62728', l: '#1f77b4', total: '#333333' };
const RUN_DASH = [null, [7, 4], [2, 3]];
const EXTRA_COLORS = ['#2ca02c', '#9467bd', '#8c564b', '#e377c2', '#ff7f0e', '#17becf'];

// Splits "knee_flexion_r_deg" / "vasti_r" / "hip_r_nm_per_kg" / "r_normal" into {base, side, rest}.
function splitSide(name) {
  const pre = /^(r|l|total)_(.+)$/.exec(name); // snow/<side>_normal_bw
  if (pre) return { base: pre[2], side: pre[1], rest: '' };
  const m = /^(.*?)_(r|l|total)(_.*)?$/.exec(name);
  if (!m) return { base: name, side: '', rest: '' };
  return { base: m[1], side: m[2], rest: m[3] || '' };
}

function prettyName(s) {
  return s.replace(/_/g, ' ');
}

// The series of a run under a prefix, grouped by base name: {base: {side: fullName}}, in the
// order the result lists them.
function groupSeries(result, prefix, suffixRe) {
  const groups = new Map();
  for (const name of Object.keys(result.series || {})) {
    if (!name.startsWith(prefix)) continue;
    let rest = name.slice(prefix.length);
    if (suffixRe) {
      if (!suffixRe.test(rest)) continue;
      rest = rest.replace(suffixRe, '');
    }
    const s = splitSide(rest);
    const key = s.base + s.rest;
    if (!groups.has(key)) groups.set(key, {});
    groups.get(key)[s.side || 'value'] = name;
  }
  return groups;
}

function sameArray(a, b) {
  if (a === b) return true;
  if (!a || !b || a.length !== b.length) return false;
  for (let i = 0; i < a.length; i++) if (Math.abs(a[i] - b[i]) > 1e-12) return false;
  return true;
}

// Marks touchdown (t = 0) and shades the ACL window on every panel.
function touchdownPlugin(windowS) {
  return {
    hooks: {
      drawClear: [
        (u) => {
          const ctx = u.ctx;
          const x0 = u.valToPos(0, 'x', true);
          const x1 = u.valToPos(windowS, 'x', true);
          const { top, height } = u.bbox;
          ctx.save();
          ctx.fillStyle = 'rgba(255, 170, 0, 0.10)';
          ctx.fillRect(x0, top, Math.max(0, x1 - x0), height);
          ctx.strokeStyle = 'rgba(0, 0, 0, 0.35)';
          ctx.setLineDash([3, 3]);
          ctx.beginPath();
          ctx.moveTo(x0, top);
          ctx.lineTo(x0, top + height);
          ctx.stroke();
          ctx.restore();
        },
      ],
    },
  };
}

// lines: [{label, t, y, color, dash}]. Returns the uPlot instance (or null when nothing to plot).
function makePanel(container, title, yLabel, lines, opts) {
  const o = opts || {};
  lines = lines.filter((l) => l.y && l.y.length);
  const box = document.createElement('div');
  box.className = 'panel';
  container.appendChild(box);
  if (!lines.length) {
    const empty = document.createElement('div');
    empty.className = 'panel-empty';
    empty.textContent = `${title}: not in this result`;
    box.appendChild(empty);
    return null;
  }
  let data;
  if (lines.every((l) => sameArray(l.t, lines[0].t))) {
    data = [lines[0].t, ...lines.map((l) => l.y)];
  } else {
    data = uPlot.join(lines.map((l) => [l.t, l.y]));
  }
  const width = Math.max(240, Math.floor(box.clientWidth || container.clientWidth || 400));
  const plot = new uPlot(
    {
      title,
      width,
      height: o.height || 210,
      scales: { x: { time: false }, y: o.yLog ? { distr: 3 } : o.yRange ? { range: o.yRange } : {} },
      axes: [
        { label: o.xLabel || 'time [s]', size: 36, labelSize: 16 },
        { label: yLabel, size: 52, labelSize: 16 },
      ],
      legend: { show: o.legend !== false, live: true },
      cursor: { sync: { key: 'landopt-t' } },
      series: [
        o.xLabel === 'iteration'
          ? { label: 'iteration', value: (u, v) => (v == null ? '' : String(Math.round(v))) }
          : o.xLabel
            ? { label: o.xLabel, value: (u, v) => (v == null ? '' : Number(v).toPrecision(3)) }
            : { label: 't', value: (u, v) => (v == null ? '' : v.toFixed(3) + ' s') },
        ...lines.map((l) => ({
          label: l.label,
          stroke: l.color,
          width: 1.6,
          dash: l.dash || undefined,
          spanGaps: true,
          value: (u, v) => (v == null ? '' : Number(v).toPrecision(3)),
        })),
      ],
      plugins: o.noTouchdown ? [] : [touchdownPlugin(o.aclWindow || 0.05)],
    },
    data,
    box,
  );
  return plot;
}

function seriesOf(run, name) {
  const s = run.result.series || {};
  return s[name];
}

// One line per side for each run of a group {side: name}.
function sideLines(runs, group, labelBase) {
  const lines = [];
  runs.forEach((run, k) => {
    const g = group(run);
    if (!g) return;
    let extra = 0;
    for (const side of Object.keys(g)) {
      const color = SIDE_COLOR[side] || EXTRA_COLORS[extra++ % EXTRA_COLORS.length];
      const who = side === 'value' ? labelBase || '' : side.toUpperCase();
      lines.push({
        label: runs.length > 1 ? `${who} ${run.label}`.trim() : who || run.label,
        t: run.result.time,
        y: seriesOf(run, g[side]),
        color,
        dash: RUN_DASH[k],
      });
    }
  });
  return lines;
}

// The tracking data of an angle panel in the paper's convention. The result has the tracked
// data as data/<coord> (model coordinates, rad) and the reported angle as angle/<signal>_deg;
// the two conventions differ by a sign and an offset (knee flexion = -knee_angle, trunk lean =
// offset - trunk_tilt), which are fitted from q/<coord> against angle/<signal>_deg of the same
// result and used only when the fit is exact (so a mismatch never draws a wrong curve).
const ANGLE_COORD = { trunk_lean: 'trunk_tilt', hip_flexion: 'hip_flexion', knee_flexion: 'knee_angle', ankle_dorsiflexion: 'ankle_angle' };
function dataAngle(result, angleName) {
  const m = /^angle\/(.*?)(?:_(r|l))?_deg$/.exec(angleName);
  const s = result.series || {};
  if (!m || !ANGLE_COORD[m[1]]) return null;
  const coord = ANGLE_COORD[m[1]] + (m[2] ? '_' + m[2] : '');
  const y = s[angleName], q = s['q/' + coord], d = s['data/' + coord];
  if (!y || !q || !d || y.length !== q.length || y.length < 2) return null;
  const deg = 180 / Math.PI;
  const x = q.map((v) => v * deg);
  const n = x.length;
  const mx = x.reduce((a, b) => a + b, 0) / n, my = y.reduce((a, b) => a + b, 0) / n;
  let sxx = 0, sxy = 0;
  for (let i = 0; i < n; i++) {
    sxx += (x[i] - mx) ** 2;
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (sxx === 0) return null;
  const k = sxy / sxx, b = my - k * mx;
  if (Math.abs(Math.abs(k) - 1) > 1e-6) return null;
  for (let i = 0; i < n; i++) if (Math.abs(y[i] - (k * x[i] + b)) > 1e-6 * Math.max(1, Math.abs(y[i]))) return null;
  return d.map((v) => (v == null ? null : k * v * deg + b));
}

function section(parent, id, title, note) {
  const s = document.createElement('section');
  s.className = 'figure';
  s.id = id;
  s.innerHTML = `<h3>${title}</h3>` + (note ? `<p class="note">${note}</p>` : '');
  const grid = document.createElement('div');
  grid.className = 'panels';
  s.appendChild(grid);
  parent.appendChild(s);
  return grid;
}

function aclWindowOf(runs) {
  for (const r of runs) {
    const w = r.result.provenance && r.result.provenance.options && r.result.provenance.options.acl;
    if (w && typeof w.window_s === 'number') return w.window_s;
  }
  return 0.05;
}

// Draws every figure of the paper for runs = [{label, result}] into parent; returns the plots.
function drawFigures(parent, runs) {
  const plots = [];
  const win = aclWindowOf(runs);
  const add = (p) => p && plots.push(p);
  const base = runs[0].result;
  const names = Object.keys(base.series || {});
  if (!names.some((n) => n.startsWith('knee_') || n.startsWith('a/'))) {
    // not a skier result (the selftest's test problem): one panel per series
    const g = section(parent, 'fig-series', 'Series', 'This result is not a skier landing: its series as they are.');
    for (const name of names.slice(0, 40)) {
      const unit = (base.units && base.units[name]) || '';
      add(
        makePanel(g, name, unit,
          runs.map((run, k) => ({ label: run.label, t: run.result.time, y: seriesOf(run, name), color: EXTRA_COLORS[k], dash: RUN_DASH[k] })),
          { noTouchdown: true }),
      );
    }
    return plots;
  }

  // Fig.: ACL force of both knees.
  let g = section(parent, 'fig-acl', 'ACL force', 'Right (red) and left (blue) knee; touchdown at 0, the shaded band is the ACL window of the objective.');
  add(
    makePanel(g, 'ACL force', 'F_ACL [BW]',
      sideLines(runs, (run) => {
        const s = run.result.series || {};
        const o = {};
        if (s['knee_r/F_acl_bw']) o.r = 'knee_r/F_acl_bw';
        if (s['knee_l/F_acl_bw']) o.l = 'knee_l/F_acl_bw';
        return o;
      }),
      { height: 260, aclWindow: win }),
  );

  // Fig.: trunk lean and joint angles.
  g = section(parent, 'fig-angles', 'Trunk lean and joint angles', 'Paper convention: trunk lean to the vertical, hip and knee flexion, ankle dorsiflexion positive; dotted: the tracked data.');
  for (const [key, sides] of groupSeries(base, 'angle/', /_deg$/)) {
    const lines = sideLines(runs, (run) => groupSeries(run.result, 'angle/', /_deg$/).get(key), prettyName(key));
    for (const side of Object.keys(sides)) {
      const d = dataAngle(base, sides[side]);
      if (d) lines.push({ label: side === 'value' ? 'data' : `data ${side.toUpperCase()}`, t: base.time, y: d, color: (SIDE_COLOR[side] || '#2ca02c') + '88', dash: [2, 3] });
    }
    add(makePanel(g, prettyName(key), 'angle [deg]', lines, { aclWindow: win }));
  }

  // Fig.: joint moments, each net moment with its quasi-static part (moment/<joint>_<side>_
  // quasistatic_nm_per_kg: inverse dynamics at zero accelerations, what gravity, the snow and
  // the velocity terms ask; net minus it is the inertia of the limb and its equipment).
  // A part of a moment (moment/<joint>_<side>_<part>_nm_per_kg) is drawn in its moment's panel.
  const MOMENT_PARTS = { _quasistatic: ['quasi-static', [1, 3]], _ski: ['from the ski', [6, 2, 1, 2]] };
  g = section(parent, 'fig-moments', 'Joint moments', 'Net joint moments per body mass; hip extension, knee extension and ankle plantarflexion positive. Thin dotted: the quasi-static part (zero accelerations: gravity, snow, velocity terms); thin dash-dot, where the result has it: the part the ski hands to the binding.');
  const momentGroups = (run) => groupSeries(run.result, 'moment/', /_nm_per_kg$/);
  for (const [key] of momentGroups({ result: base })) {
    if (Object.keys(MOMENT_PARTS).some((p) => key.endsWith(p))) continue;
    const lines = sideLines(runs, (run) => momentGroups(run).get(key));
    for (const [suffix, [what, dash]] of Object.entries(MOMENT_PARTS)) {
      for (const l of sideLines(runs, (run) => momentGroups(run).get(key + suffix)))
        lines.push({ ...l, label: `${l.label} ${what}`, color: l.color + '99', dash });
    }
    add(makePanel(g, prettyName(key) + ' moment', 'moment [N m/kg]', lines, { aclWindow: win }));
  }

  // Fig.: the 16 activations, one panel per muscle and side.
  g = section(parent, 'fig-activations', 'Muscle activations', 'All 16 muscles, activation 0..1.');
  g.classList.add('small');
  for (const name of Object.keys(base.series || {})) {
    if (!name.startsWith('a/')) continue;
    const side = splitSide(name.slice(2)).side;
    add(
      makePanel(g, prettyName(name.slice(2)), 'activation',
        runs.map((run, k) => ({
          label: run.label,
          t: run.result.time,
          y: seriesOf(run, name),
          color: SIDE_COLOR[side] || '#333',
          dash: RUN_DASH[k],
        })),
        { height: 150, yRange: [0, 1], legend: runs.length > 1, aclWindow: win }),
    );
  }

  // Fig.: snow forces.
  g = section(parent, 'fig-snow', 'Snow forces', 'Per ski and total, in body weights.');
  for (const [key] of groupSeries(base, 'snow/', /_bw$/)) {
    add(
      makePanel(g, 'snow ' + prettyName(key), 'force [BW]',
        sideLines(runs, (run) => groupSeries(run.result, 'snow/', /_bw$/).get(key)),
        { aclWindow: win }),
    );
  }

  // Where each ski's snow force acts (snow/<side>_cop_ahead_of_ankle_m, _knee_ahead_of_cop_m):
  // a centre of pressure far ahead of the ankle with the knee behind it is a flexing demand.
  g = section(parent, 'fig-cop', 'Centre of pressure', 'Each ski\'s centre of pressure ahead of its ankle, and the knee ahead of it, along the slope [m]; empty while the ski is in the air.');
  for (const [key] of groupSeries(base, 'snow/', /_m$/)) {
    add(
      makePanel(g, prettyName(key), 'distance [m]',
        sideLines(runs, (run) => groupSeries(run.result, 'snow/', /_m$/).get(key)),
        { aclWindow: win }),
    );
  }

  // Knee loading (the paper's eqs. 6-8): per knee, all terms.
  g = section(parent, 'fig-knee', 'Knee loading', 'Axial and anterior-posterior knee reaction, tibiofemoral contact, ligament and ACL force.');
  for (const side of ['r', 'l']) {
    const lines = [];
    runs.forEach((run, k) => {
      let c = 0;
      for (const term of ['Fax', 'Fap', 'Ftf', 'Flig', 'F_acl']) {
        const y = seriesOf(run, `knee_${side}/${term}_bw`);
        const color = EXTRA_COLORS[c++];
        if (y) lines.push({ label: runs.length > 1 ? `${term} ${run.label}` : term, t: run.result.time, y, color, dash: RUN_DASH[k] });
      }
    });
    add(makePanel(g, side === 'r' ? 'right knee' : 'left knee', 'force [BW]', lines, { aclWindow: win }));
  }
  return plots;
}

// IPOPT convergence while a job runs: objective and primal infeasibility per iteration.
function drawConvergence(container, iterations) {
  container.innerHTML = '';
  if (!iterations || iterations.length < 2) return null;
  const n = iterations.map((r) => r.n);
  const pos = (v) => (typeof v === 'number' && v > 0 ? v : null);
  return makePanel(container, 'IPOPT convergence', 'value (log)',
    [
      { label: 'objective', t: n, y: iterations.map((r) => pos(r.objective)), color: '#2ca02c' },
      { label: 'inf_pr', t: n, y: iterations.map((r) => pos(r.inf_pr)), color: '#9467bd' },
    ],
    { noTouchdown: true, xLabel: 'iteration', height: 180, yLog: true });
}

// The paper's parameter study: peak ACL force of both knees against the ACL weight w, from a
// sweep's (or study's) summary.stages (api/runner.c). Returns the plot, or null for fewer than
// two weights.
function drawSweep(parent, doc) {
  const rows = ((doc && doc.summary && doc.summary.stages) || []).filter((r) => typeof r.weight === 'number');
  if (rows.length < 3) return null;
  rows.sort((a, b) => a.weight - b.weight);
  const w = rows.map((r) => r.weight);
  const pk = (side) => rows.map((r) => (r.peak_acl_bw && typeof r.peak_acl_bw[side] === 'number' ? r.peak_acl_bw[side] : null));
  const g = section(parent, 'fig-sweep', 'ACL weight sweep', 'Peak ACL force of each knee against the weight w of the ACL term (the paper\'s parameter study).');
  return makePanel(g, 'peak ACL force vs w', 'peak F_ACL [BW]',
    [
      { label: 'R', t: w, y: pk('r'), color: SIDE_COLOR.r },
      { label: 'L', t: w, y: pk('l'), color: SIDE_COLOR.l },
    ],
    { noTouchdown: true, xLabel: 'ACL weight w', height: 240 });
}
