"use strict";
const DATA = JSON.parse(document.getElementById("data").textContent);
const runs = DATA.runs;
const T = Math.max(...runs.map(r => r.t[r.t.length - 1]));
let t = 0, playing = false, speed = 1, last = null;
const $ = id => document.getElementById(id);

// The sample of a run at time t: the last with t_i <= t (the row in force at t).
function index(r, time) {
  let lo = 0, hi = r.t.length - 1;
  if (time >= r.t[hi]) return hi;
  while (hi - lo > 1) { const m = (lo + hi) >> 1; if (r.t[m] <= time) lo = m; else hi = m; }
  return lo;
}

// The paths' frame: every point of every run, with a margin of the capture radius.
const xs = [], ys = [];
for (const r of runs) { xs.push(...r.px, ...r.ex); ys.push(...r.py, ...r.ey); }
const pad = Math.max(...runs.map(r => r.capture_radius)) + 0.5;
const box = { x0: Math.min(...xs) - pad, x1: Math.max(...xs) + pad, y0: Math.min(...ys) - pad, y1: Math.max(...ys) + pad };

function pathsView() {
  const c = $("paths"), g = c.getContext("2d");
  const s = Math.min((c.width - 60) / (box.x1 - box.x0), (c.height - 40) / (box.y1 - box.y0));
  const X = x => 50 + (x - box.x0) * s, Y = y => c.height - 30 - (y - box.y0) * s;
  return { c, g, s, X, Y };
}

function axes(v) {
  const { c, g, X, Y } = v;
  g.strokeStyle = "#ddd"; g.fillStyle = "#666"; g.font = "11px sans-serif"; g.lineWidth = 1;
  const step = niceStep((box.x1 - box.x0) / 8);
  for (let x = Math.ceil(box.x0 / step) * step; x <= box.x1; x += step) {
    g.beginPath(); g.moveTo(X(x), Y(box.y0)); g.lineTo(X(x), Y(box.y1)); g.stroke(); g.fillText(fmt(x), X(x) - 8, c.height - 14);
  }
  for (let y = Math.ceil(box.y0 / step) * step; y <= box.y1; y += step) {
    g.beginPath(); g.moveTo(X(box.x0), Y(y)); g.lineTo(X(box.x1), Y(y)); g.stroke(); g.fillText(fmt(y), 4, Y(y) + 4);
  }
  g.fillText("x (m)", c.width - 40, c.height - 2); g.fillText("y (m)", 4, 12);
}

function niceStep(raw) { const p = Math.pow(10, Math.floor(Math.log10(raw))); const m = raw / p; return (m < 2 ? 1 : m < 5 ? 2 : 5) * p; }
function fmt(x) { return Math.abs(x) < 1e-9 ? "0" : (+x.toPrecision(3)).toString(); }

function drawPaths() {
  const v = pathsView(), { c, g, s, X, Y } = v;
  g.clearRect(0, 0, c.width, c.height);
  axes(v);
  for (const r of runs) {
    const k = index(r, t);
    g.lineWidth = 2; g.strokeStyle = r.color;
    g.setLineDash([]); g.beginPath();
    for (let i = 0; i <= k; i++) { if (i) g.lineTo(X(r.px[i]), Y(r.py[i])); else g.moveTo(X(r.px[i]), Y(r.py[i])); }
    g.stroke();
    g.setLineDash([6, 4]); g.beginPath();
    for (let i = 0; i <= k; i++) { if (i) g.lineTo(X(r.ex[i]), Y(r.ey[i])); else g.moveTo(X(r.ex[i]), Y(r.ey[i])); }
    g.stroke(); g.setLineDash([]);
    // Capture circle, the pursuer's body (a triangle along its heading) and the evader's dot.
    const px = X(r.px[k]), py = Y(r.py[k]), phi = r.phi[k];
    g.strokeStyle = r.color; g.lineWidth = 1; g.globalAlpha = 0.5;
    g.beginPath(); g.arc(px, py, r.capture_radius * s, 0, 2 * Math.PI); g.stroke(); g.globalAlpha = 1;
    const L = 14, W = 8, cs = Math.cos(phi), sn = Math.sin(phi);
    g.fillStyle = r.color; g.beginPath();
    g.moveTo(px + L * cs, py - L * sn);
    g.lineTo(px - 6 * cs - W * sn, py + 6 * sn - W * cs);
    g.lineTo(px - 6 * cs + W * sn, py + 6 * sn + W * cs);
    g.closePath(); g.fill();
    g.beginPath(); g.arc(X(r.ex[k]), Y(r.ey[k]), 5, 0, 2 * Math.PI); g.fill();
  }
}

// Four signal panels, each with its own vertical scale.
const PANELS = [
  { name: "F3 (N)", series: r => [[r.F3, []], [r.F3_hat, [6, 4]]], bounds: r => r.traction_peak },
  { name: "v (m/s)", series: r => [[r.v, []]], bounds: r => null },
  { name: "yaw rate (rad/s)", series: r => [[r.phidot, []]], bounds: r => null },
  { name: "torque (N·m)", series: r => [[r.tau1, []], [r.tau2, [6, 4]]], bounds: r => r.torque_limit },
];
const ranges = PANELS.map(p => {
  let lo = Infinity, hi = -Infinity;
  for (const r of runs) {
    for (const [ys] of p.series(r)) if (ys) for (const y of ys) if (y !== null) { lo = Math.min(lo, y); hi = Math.max(hi, y); }
    const b = p.bounds(r); if (b) { lo = Math.min(lo, -b); hi = Math.max(hi, b); }
  }
  if (!isFinite(lo)) { lo = -1; hi = 1; }
  if (hi - lo < 1e-9) { lo -= 1; hi += 1; }
  const m = 0.05 * (hi - lo);
  return [lo - m, hi + m];
});

function drawSignals() {
  const c = $("signals"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  const h = c.height / PANELS.length, left = 60, right = c.width - 10;
  const X = time => left + (right - left) * time / T;
  PANELS.forEach((p, j) => {
    const [lo, hi] = ranges[j], top = j * h + 6, bot = (j + 1) * h - 16;
    const Y = y => bot - (bot - top) * (y - lo) / (hi - lo);
    g.strokeStyle = "#ccc"; g.lineWidth = 1; g.setLineDash([]); g.strokeRect(left, top, right - left, bot - top);
    g.fillStyle = "#444"; g.font = "11px sans-serif"; g.fillText(p.name, 4, top + 10);
    g.fillText(fmt(hi), 4, top + 22); g.fillText(fmt(lo), 4, bot);
    if (j === PANELS.length - 1) { for (let k = 0; k <= 5; k++) g.fillText(fmt(T * k / 5), X(T * k / 5) - 8, bot + 12); g.fillText("t (s)", right - 24, bot + 12); }
    for (const r of runs) {
      const b = p.bounds(r);
      if (b) { g.strokeStyle = r.color; g.setLineDash([2, 3]); for (const y of [b, -b]) { g.beginPath(); g.moveTo(left, Y(y)); g.lineTo(right, Y(y)); g.stroke(); } }
      for (const [ys, dash] of p.series(r)) {
        if (!ys) continue;
        g.strokeStyle = r.color; g.setLineDash(dash); g.lineWidth = 1.5; g.beginPath();
        let pen = false;
        for (let i = 0; i < ys.length; i++) {
          if (ys[i] === null) { pen = false; continue; }
          if (pen) g.lineTo(X(r.t[i]), Y(ys[i])); else { g.moveTo(X(r.t[i]), Y(ys[i])); pen = true; }
        }
        g.stroke();
      }
    }
    g.setLineDash([]);
  });
  g.strokeStyle = "#000"; g.lineWidth = 1; g.beginPath(); g.moveTo(X(t), 0); g.lineTo(X(t), c.height); g.stroke();
}

const SEGMENTS = ["", "straight", "curve"];
function draw() {
  drawPaths(); drawSignals();
  $("clock").textContent = "t = " + t.toFixed(3) + " s";
  $("segment").textContent = runs.map(r => r.name + ": " + (SEGMENTS[r.segment[index(r, t)]] || "—")).join(" · ");
  $("slider").value = Math.round(1000 * t / T);
}

function tick() {
  const now = performance.now();
  if (playing && last !== null) {
    t = Math.min(T, t + speed * (now - last) / 1000);
    if (t >= T) { playing = false; $("play").textContent = "Play"; }
    draw();
  }
  last = now;
}

$("play").addEventListener("click", () => {
  if (t >= T) t = 0;
  playing = !playing; last = performance.now();
  $("play").textContent = playing ? "Pause" : "Play";
});
$("speed").addEventListener("change", e => { speed = +e.target.value; });
$("slider").addEventListener("input", e => { t = T * e.target.value / 1000; draw(); });
// The legend is built as elements with text (a run's name is the user's: never markup).
for (const r of runs) {
  const entry = document.createElement("span"), swatch = document.createElement("span");
  swatch.className = "swatch"; swatch.style.background = r.color;
  entry.append(swatch, document.createTextNode(r.name + " — " + r.outcome));
  $("legend").append(entry);
}
draw();
setInterval(tick, 16);

// For the browser test (view.html#probe): press play, read the markers after a second of
// playing, seek with the slider, read them again; the readings go into <pre id="probe">.
if (location.hash === "#probe") {
  const read = () => runs.map(r => { const k = index(r, t); return { t, k, pursuer: [r.px[k], r.py[k]], evader: [r.ex[k], r.ey[k]] }; });
  const out = { T, loaded: read() };
  $("play").click();
  setTimeout(() => {
    out.played = read();
    const s = $("slider"); s.value = 400; s.dispatchEvent(new Event("input"));
    out.seeked = read();
    $("probe").textContent = JSON.stringify(out);
  }, 1000);
}
