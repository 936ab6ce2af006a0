// stick.js: the animated stick figure of skier and skis through the landing, on a canvas.
//
// result.stick holds, per grid node, the body points of lo_model_outputs (core/model.h): each
// of the 23 bodies contributes its proximal and distal point, so consecutive pairs of points
// are one segment: the trunk (hip -> shoulder), thighs, shanks, feet, then the 16 free ski
// segments (tail-side -> tip-side end). Coordinates are metres in the slope frame: x down the
// slope, y normal to it, the snow surface at y = 0. Nested [[x, y], ...] or flat [x, y, x, y, ...]
// arrays are both accepted.
//
// The camera follows the first run's hip horizontally (the skier travels metres in 0.37 s), with
// snow ticks every 0.5 m so the motion stays visible; a second run is drawn on top in orange.
// Playback is slowed (default 1/10 of real time); a slider scrubs through time.

const RUN_COLORS = [
  { body: '#222222', ski: '#1f77b4', head: '#222222' },
  { body: 'rgba(230, 120, 0, 0.85)', ski: 'rgba(230, 120, 0, 0.85)', head: 'rgba(230,120,0,0.85)' },
];

function framePoints(frame) {
  if (!Array.isArray(frame)) return [];
  const flat = [];
  const walk = (a) => {
    for (const v of a) {
      if (Array.isArray(v)) walk(v);
      else flat.push(Number(v));
    }
  };
  walk(frame);
  const pts = [];
  for (let i = 0; i + 1 < flat.length; i += 2) pts.push([flat[i], flat[i + 1]]);
  return pts;
}

class StickAnimation {
  // runs: [{label, result}] with result.time and result.stick
  constructor(container, runs) {
    this.runs = runs.filter((r) => Array.isArray(r.result.stick) && r.result.stick.length);
    this.container = container;
    this.playing = false;
    this.speed = 0.1;
    if (!this.runs.length) {
      container.innerHTML = '<p class="note">This result has no stick-figure points.</p>';
      return;
    }
    this.frames = this.runs.map((r) => r.result.stick.map(framePoints));
    this.times = this.runs.map((r) => r.result.time || r.result.stick.map((_, i) => i));
    const t0 = Math.min(...this.times.map((t) => t[0]));
    const t1 = Math.max(...this.times.map((t) => t[t.length - 1]));
    this.t0 = t0;
    this.t1 = t1;
    this.t = t0;
    this.computeExtent();

    container.innerHTML = `
      <div class="stick-controls">
        <button type="button" class="play">Play</button>
        <input type="range" class="scrub" min="0" max="1000" value="0" aria-label="time">
        <span class="stick-time"></span>
        <label>speed <select class="speed">
          <option value="0.02">1/50</option><option value="0.05">1/20</option>
          <option value="0.1" selected>1/10</option><option value="0.25">1/4</option>
          <option value="1">real time</option></select></label>
      </div>
      <canvas class="stick" width="900" height="420"></canvas>
      <div class="stick-legend">${this.runs
        .map((r, k) => `<span style="color:${RUN_COLORS[k % 2].body}">&#9644; ${esc(r.label)}</span>`)
        .join(' ')}</div>`;
    this.canvas = container.querySelector('canvas');
    this.btn = container.querySelector('.play');
    this.scrub = container.querySelector('.scrub');
    this.label = container.querySelector('.stick-time');
    this.btn.addEventListener('click', () => (this.playing ? this.pause() : this.play()));
    this.scrub.addEventListener('input', () => {
      this.pause();
      this.t = this.t0 + (this.t1 - this.t0) * (this.scrub.value / 1000);
      this.draw();
    });
    container.querySelector('.speed').addEventListener('change', (e) => {
      this.speed = Number(e.target.value);
    });
    this.resize();
    // start at touchdown when the grid contains it
    if (this.t0 < 0 && this.t1 > 0) this.t = 0;
    this.draw();
  }

  // Extent of the figure relative to the followed hip (point 0 of run 0), over all frames.
  computeExtent() {
    let xmin = Infinity, xmax = -Infinity, ymin = 0, ymax = -Infinity;
    this.frames.forEach((frames, k) => {
      frames.forEach((pts, i) => {
        const hip = this.hipAt(this.times[k][i]);
        for (const [x, y] of pts) {
          if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
          xmin = Math.min(xmin, x - hip);
          xmax = Math.max(xmax, x - hip);
          ymin = Math.min(ymin, y);
          ymax = Math.max(ymax, y);
        }
      });
    });
    if (!Number.isFinite(xmin)) (xmin = -1), (xmax = 1), (ymax = 2);
    const pad = 0.15;
    this.ext = { xmin: xmin - pad, xmax: xmax + pad, ymin: ymin - pad, ymax: ymax + 0.35 };
  }

  hipAt(t) {
    const f = this.frameIndex(0, t);
    const p = this.frames[0][f] && this.frames[0][f][0];
    return p ? p[0] : 0;
  }

  frameIndex(k, t) {
    const ts = this.times[k];
    let best = 0;
    for (let i = 1; i < ts.length; i++) if (Math.abs(ts[i] - t) < Math.abs(ts[best] - t)) best = i;
    return best;
  }

  resize() {
    const w = Math.max(320, Math.min(1100, this.container.clientWidth || 900));
    const e = this.ext;
    const aspect = (e.ymax - e.ymin) / (e.xmax - e.xmin);
    const h = Math.max(200, Math.min(560, Math.round(w * aspect)));
    // when the height is the limit, narrow the canvas to the figure's own aspect
    this.canvas.width = Math.max(320, Math.min(w, Math.round(h / aspect)));
    this.canvas.height = h;
  }

  play() {
    this.playing = true;
    this.btn.textContent = 'Pause';
    if (this.t >= this.t1) this.t = this.t0;
    let last = performance.now();
    const step = (now) => {
      if (!this.playing) return;
      const dt = (now - last) / 1000;
      last = now;
      this.t += dt * this.speed;
      if (this.t > this.t1) this.t = this.t0; // loop
      this.draw();
      this.raf = requestAnimationFrame(step);
    };
    this.raf = requestAnimationFrame(step);
  }

  pause() {
    this.playing = false;
    if (this.btn) this.btn.textContent = 'Play';
    if (this.raf) cancelAnimationFrame(this.raf);
  }

  destroy() {
    this.pause();
  }

  draw() {
    const c = this.canvas;
    if (!c) return;
    const ctx = c.getContext('2d');
    const e = this.ext;
    const s = Math.min(c.width / (e.xmax - e.xmin), c.height / (e.ymax - e.ymin));
    const hip = this.hipAt(this.t);
    const ox = (c.width - (e.xmax - e.xmin) * s) / 2; // centre the figure
    const X = (x) => ox + (x - hip - e.xmin) * s;
    const Y = (y) => c.height - (y - e.ymin) * s;
    ctx.clearRect(0, 0, c.width, c.height);
    // snow
    ctx.fillStyle = '#eef4fb';
    ctx.fillRect(0, Y(0), c.width, c.height - Y(0));
    ctx.strokeStyle = '#7a9cc6';
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.moveTo(0, Y(0));
    ctx.lineTo(c.width, Y(0));
    ctx.stroke();
    ctx.fillStyle = '#7a9cc6';
    const first = Math.floor((hip + e.xmin - ox / s) / 0.5) * 0.5;
    for (let x = first; X(x) < c.width; x += 0.5) {
      ctx.fillRect(X(x) - 1, Y(0), 2, 6);
    }
    this.frames.forEach((frames, k) => {
      const pts = frames[this.frameIndex(k, this.t)] || [];
      const col = RUN_COLORS[k % 2];
      for (let j = 0; j + 1 < pts.length; j += 2) {
        const seg = j / 2; // body index: 0 trunk, 1..6 legs, 7.. ski segments
        ctx.strokeStyle = seg >= 7 ? col.ski : col.body;
        ctx.lineWidth = seg >= 7 ? 3 : seg === 0 ? 5 : 4;
        ctx.lineCap = 'round';
        ctx.beginPath();
        ctx.moveTo(X(pts[j][0]), Y(pts[j][1]));
        ctx.lineTo(X(pts[j + 1][0]), Y(pts[j + 1][1]));
        ctx.stroke();
        ctx.fillStyle = col.body;
        ctx.beginPath();
        ctx.arc(X(pts[j][0]), Y(pts[j][1]), 2.5, 0, 2 * Math.PI);
        ctx.fill();
      }
      if (pts.length >= 2) {
        // head: beyond the shoulder along the trunk
        const [hx, hy] = pts[0], [sx, sy] = pts[1];
        const L = Math.hypot(sx - hx, sy - hy) || 1;
        const r = 0.11;
        const cx = sx + ((sx - hx) / L) * (r + 0.04), cy = sy + ((sy - hy) / L) * (r + 0.04);
        ctx.strokeStyle = col.head;
        ctx.lineWidth = 2.5;
        ctx.beginPath();
        ctx.arc(X(cx), Y(cy), r * s, 0, 2 * Math.PI);
        ctx.stroke();
      }
    });
    const ms = (this.t * 1000).toFixed(0);
    this.label.textContent = `t = ${ms} ms ${this.t < 0 ? '(before touchdown)' : '(after touchdown)'}`;
    this.scrub.value = String(Math.round(((this.t - this.t0) / (this.t1 - this.t0 || 1)) * 1000));
  }
}
