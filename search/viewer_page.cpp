// The viewer's page (search/viewer.h): its style, its script, and the data they play back,
// in one self-contained HTML file.
#include <stdexcept>
#include <string>

#include "search/viewer.h"
#include "sim/input.h"

namespace mldm::search {

namespace {

// The page's style and script; the data goes in a <script type="application/json"> before it.
constexpr const char* kStyle = R"CSS(
body { font: 14px/1.35 system-ui, sans-serif; margin: 12px; color: #222; background: #fff; }
h1 { font-size: 18px; margin: 0 0 8px; }
#table-box { max-height: 260px; overflow: auto; margin-bottom: 10px; border: 1px solid #ccc; }
table.clusters { border-collapse: collapse; width: 100%; }
table.clusters th, table.clusters td { padding: 3px 8px; border-bottom: 1px solid #eee; text-align: left; white-space: nowrap; }
table.clusters th { cursor: pointer; background: #f4f4f4; position: sticky; top: 0; }
table.clusters tr.selected td { background: #e3efff; }
table.clusters tbody tr { cursor: pointer; }
#main { display: flex; gap: 12px; align-items: flex-start; }
#map-box { flex: 1 1 auto; min-width: 400px; border: 1px solid #ccc; }
#map { width: 100%; height: auto; max-height: 72vh; display: block; background: #fafafa; }
#side { flex: 0 0 330px; }
#terms { border-collapse: collapse; width: 100%; margin: 6px 0; }
#terms td, #terms th { border: 1px solid #ddd; padding: 2px 6px; text-align: right; }
#terms th:first-child, #terms td:first-child { text-align: left; }
#terms td.chosen { background: #fff2cc; font-weight: 600; }
#controls { display: flex; gap: 8px; align-items: center; margin: 8px 0; }
#slider { flex: 1; }
#timeline { width: 100%; height: 70px; display: block; border: 1px solid #ccc; background: #fcfcfc; }
.legend span { display: inline-block; margin-right: 10px; font-size: 12px; }
.sw { display: inline-block; width: 10px; height: 10px; margin-right: 3px; vertical-align: middle; }
#events { font-size: 12px; max-height: 180px; overflow: auto; }
#failure-note { color: #b00; font-weight: 600; }
)CSS";

constexpr const char* kScript = R"JS(
(function () {
'use strict';
window.addEventListener('error', function (e) { document.body.dataset.error = String(e.message); document.title = 'ERROR: ' + e.message; });
const all = JSON.parse(document.getElementById('data').textContent);
const entries = all.entries;
const NS = 'http://www.w3.org/2000/svg';
const $ = function (id) { return document.getElementById(id); };
function el(tag, attrs, parent) {
  const e = document.createElementNS(NS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}
function fmt(v, n) { return (v === null || v === undefined) ? '-' : Number(v).toFixed(n === undefined ? 3 : n); }
function pts(flat) { let s = ''; for (let i = 0; i + 1 < flat.length; i += 2) s += flat[i] + ',' + (-flat[i + 1]) + ' '; return s; }
function pairs(list) { let s = ''; for (const p of list) s += p[0] + ',' + (-p[1]) + ' '; return s; }
const COLORS = { pose_jump: '#d62728', hidden_hazard: '#6a0dad', graph_drop: '#ff7f0e', graph_delay: '#8c564b', graph_spurious: '#e6b800' };

let ep = null, now = 0, playing = false, speed = 4, lastFrame = 0, layers = {}, coverN = -1;

// The cluster table: sortable by any column, filtered by kind.
function buildTable() {
  if (entries.length < 2) { $('table-box').style.display = 'none'; $('kind-filter').style.display = 'none'; return; }
  const cols = all.columns;
  const head = $('table-head');
  head.innerHTML = '';
  cols.forEach(function (c) {
    const th = document.createElement('th');
    th.textContent = c;
    th.dataset.col = c;
    th.addEventListener('click', function () { sortBy(c); });
    head.appendChild(th);
  });
  const kinds = Array.from(new Set(entries.map(function (e) { return e.row.kind; }))).sort();
  const sel = $('kind-filter');
  kinds.forEach(function (k) { const o = document.createElement('option'); o.value = k; o.textContent = k; sel.appendChild(o); });
  sel.addEventListener('change', function () { kindFilter = sel.value; renderRows(); });
  renderRows();
}
let sortCol = null, sortDir = 1, kindFilter = '';
function sortBy(c) { sortDir = (sortCol === c) ? -sortDir : 1; sortCol = c; renderRows(); }
function renderRows() {
  const body = $('table-body'), kind = kindFilter;
  const cols = all.columns;
  let idx = entries.map(function (e, i) { return i; }).filter(function (i) { return !kind || entries[i].row.kind === kind; });
  if (sortCol) idx.sort(function (a, b) {
    const x = entries[a].row[sortCol], y = entries[b].row[sortCol];
    return (typeof x === 'number' && typeof y === 'number' ? x - y : String(x).localeCompare(String(y))) * sortDir;
  });
  body.innerHTML = '';
  idx.forEach(function (i) {
    const tr = document.createElement('tr');
    tr.dataset.entry = i;
    tr.dataset.kind = entries[i].row.kind;
    if (ep === entries[i].episode) tr.className = 'selected';
    cols.forEach(function (c) { const td = document.createElement('td'); const v = entries[i].row[c]; td.textContent = typeof v === 'number' ? (Number.isInteger(v) ? v : v.toFixed(2)) : v; tr.appendChild(td); });
    tr.addEventListener('click', function () { select(i); });
    body.appendChild(tr);
  });
  $('table-body').dataset.rows = idx.length;
}

function gridImage(g, fill) {
  const c = document.createElement('canvas');
  c.width = g.nx; c.height = g.ny;
  const ctx = c.getContext('2d');
  fill(ctx, function (k) { return [k % g.nx, g.ny - 1 - Math.floor(k / g.nx)]; });
  return c;
}
function placeImage(layer, g) {
  return el('image', { x: g.origin[0], y: -(g.origin[1] + g.ny * g.res), width: g.nx * g.res, height: g.ny * g.res,
                        preserveAspectRatio: 'none', style: 'image-rendering: pixelated' }, layer);
}

function select(i) {
  ep = entries[i].episode;
  document.body.dataset.entry = i;
  const svg = $('map');
  svg.innerHTML = '';
  setView(fitWhole ? null : 8);
  layers = {};
  for (const name of ['terrain', 'coverage', 'world', 'irm', 'path', 'trails', 'marks', 'robot']) layers[name] = el('g', { id: 'layer-' + name }, svg);
  // Terrain: risk from yellow to red, lethal ground purple.
  const tg = ep.terrain;
  const terr = gridImage(tg, function (ctx, at) {
    const levels = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/';
    for (let k = 0; k < tg.cells.length; ++k) {
      const ch = tg.cells[k];
      if (ch === 'A') continue;
      const p = at(k);
      if (ch === '!') { ctx.fillStyle = '#4b0055'; ctx.fillRect(p[0], p[1], 1, 1); continue; }
      const r = levels.indexOf(ch) / 63;
      if (r < 0.05) continue;
      ctx.fillStyle = 'rgba(230,' + Math.round(200 - 150 * r) + ',40,' + Math.min(0.85, 1.5 * r) + ')';
      ctx.fillRect(p[0], p[1], 1, 1);
    }
  });
  const cg = ep.coverage;
  const solid = gridImage(cg, function (ctx, at) {
    ctx.fillStyle = '#c8c8c8';
    let k = 0, free = false;
    for (const run of cg.free_runs) {
      if (!free) for (let i = k; i < k + run; ++i) { const p = at(i); ctx.fillRect(p[0], p[1], 1, 1); }
      k += run; free = !free;
    }
  });
  placeImage(layers.terrain, cg).setAttribute('href', solid.toDataURL());
  placeImage(layers.terrain, tg).setAttribute('href', terr.toDataURL());
  layers.coverImage = placeImage(layers.coverage, ep.coverage);
  layers.coverImage.setAttribute('opacity', '0.55');
  coverN = -1;
  for (const s of ep.shapes) {
    const style = s.k === 'fence' ? { fill: 'none', stroke: '#ff8c1a', 'stroke-width': 0.12, 'stroke-dasharray': '0.4 0.2' }
                                  : { fill: s.solid ? '#bbb' : 'none', stroke: '#333', 'stroke-width': 0.1 };
    if (s.circle) el('circle', Object.assign({ cx: s.circle[0], cy: -s.circle[1], r: s.circle[2] }, style, { fill: '#bbb' }), layers.world);
    else el(s.closed ? 'polygon' : 'polyline', Object.assign({ points: pts(s.pts) }, style), layers.world);
  }
  layers.trueTrail = el('polyline', { fill: 'none', stroke: '#1f77b4', 'stroke-width': 0.08 }, layers.trails);
  layers.estTrail = el('polyline', { fill: 'none', stroke: '#ff7f0e', 'stroke-width': 0.06, 'stroke-dasharray': '0.25 0.15' }, layers.trails);
  layers.truePose = el('polygon', { fill: '#1f77b4', stroke: '#fff', 'stroke-width': 0.03, id: 'true-pose' }, layers.robot);
  layers.estPose = el('polygon', { fill: 'none', stroke: '#ff7f0e', 'stroke-width': 0.08, id: 'est-pose' }, layers.robot);
  // Disturbances on the map: hidden hazards as the discs they blind, spurious frontiers, jumps.
  layers.marks.innerHTML = '';
  ep.disturbances.forEach(function (d, i) {
    if (d.kind === 'hidden_hazard') d.el = el('circle', { cx: d.x, cy: -d.y, r: d.radius_m, fill: 'rgba(106,13,173,0.08)', stroke: COLORS.hidden_hazard, 'stroke-width': 0.06, 'stroke-dasharray': '0.3 0.2' }, layers.marks);
    if (d.kind === 'graph_spurious') d.el = el('rect', { x: d.x - 0.3, y: -d.y - 0.3, width: 0.6, height: 0.6, fill: COLORS.graph_spurious, stroke: '#333', 'stroke-width': 0.04 }, layers.marks);
    // Every disturbance is also marked where the robot was when it came: a jump as the step of
    // the estimate away from the truth, the others as a dot.
    const k = sampleAt(d.t), s = ep.samples;
    if (k >= 0) {
      const x = s.x[k], y = s.y[k];
      d.at = el('g', { class: 'dist-at' }, layers.marks);
      if (d.kind === 'pose_jump') {
        el('line', { x1: x, y1: -y, x2: x + d.dx, y2: -(y + d.dy), stroke: COLORS.pose_jump, 'stroke-width': 0.12 }, d.at);
        el('circle', { cx: x + d.dx, cy: -(y + d.dy), r: 0.18, fill: COLORS.pose_jump }, d.at);
      } else {
        el('circle', { cx: x, cy: -y, r: 0.22, fill: COLORS[d.kind], stroke: '#fff', 'stroke-width': 0.04 }, d.at);
      }
      el('title', {}, d.at).textContent = d.kind + ' at ' + fmt(d.t, 1) + ' s';
      d.at.style.display = 'none';
    }
    if (d.el) d.el.style.display = 'none';
  });
  if (ep.failure) {
    layers.failure = el('g', { id: 'failure-mark' }, layers.marks);
    el('circle', { cx: ep.failure.x, cy: -ep.failure.y, r: 0.6, fill: 'none', stroke: '#d00', 'stroke-width': 0.15 }, layers.failure);
    el('path', { d: 'M' + (ep.failure.x - 0.4) + ',' + (-ep.failure.y - 0.4) + 'l0.8,0.8m0,-0.8l-0.8,0.8', stroke: '#d00', 'stroke-width': 0.15 }, layers.failure);
  }
  $('slider').max = ep.end_s;
  $('slider').step = 0.1;
  $('title-line').textContent = ep.scenario + ', ' + ep.planner + ': ' + (ep.failure ? ep.failure.kind + ' at ' + fmt(ep.failure.t, 1) + ' s' : 'no failure') +
    ', ' + ep.steps + ' steps, log-likelihood ' + fmt(ep.log_likelihood, 2) + ', reset seed ' + ep.reset_seed;
  buildTimeline();
  listEvents();
  renderRows();
  setTime(Math.min(now, ep.end_s));
}

// The view: the episode's extent and 8 m around it (within the world), or the whole world.
let fitWhole = false;
function setView(margin) {
  const b = ep.bounds, s = ep.samples;
  let x0 = b[0], y0 = b[1], x1 = b[2], y1 = b[3];
  if (margin !== null && s.x.length) {
    x0 = Math.min.apply(null, s.x.concat(s.ex)); x1 = Math.max.apply(null, s.x.concat(s.ex));
    y0 = Math.min.apply(null, s.y.concat(s.ey)); y1 = Math.max.apply(null, s.y.concat(s.ey));
    const m = margin, w = Math.max(x1 - x0 + 2 * m, 20), h = Math.max(y1 - y0 + 2 * m, 14);
    const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    x0 = Math.max(b[0], cx - w / 2); x1 = Math.min(b[2], cx + w / 2); y0 = Math.max(b[1], cy - h / 2); y1 = Math.min(b[3], cy + h / 2);
  }
  const pad = 0.5;
  $('map').setAttribute('viewBox', (x0 - pad) + ' ' + (-y1 - pad) + ' ' + (x1 - x0 + 2 * pad) + ' ' + (y1 - y0 + 2 * pad));
}
$('zoom').addEventListener('click', function () { fitWhole = !fitWhole; $('zoom').textContent = fitWhole ? 'Fit episode' : 'Whole world'; setView(fitWhole ? null : 8); });

function tx(t) { return 10 + (t / Math.max(ep.end_s, 1e-9)) * 980; }
function buildTimeline() {
  const svg = $('timeline');
  svg.innerHTML = '';
  svg.setAttribute('viewBox', '0 0 1000 70');
  el('line', { x1: 10, y1: 40, x2: 990, y2: 40, stroke: '#999', 'stroke-width': 1 }, svg);
  for (let s = 0; s <= ep.end_s; s += (ep.end_s > 300 ? 60 : 10)) {
    el('line', { x1: tx(s), y1: 40, x2: tx(s), y2: 44, stroke: '#999' }, svg);
    const lab = el('text', { x: tx(s), y: 56, 'font-size': 9, 'text-anchor': 'middle', fill: '#666' }, svg);
    lab.textContent = s + ' s';
  }
  // Terrain bias a step, as a thin bar chart above the axis.
  ep.terrain_bias.forEach(function (tb, k) {
    const b = tb[1], h = Math.min(12, Math.abs(b) * 8);
    const next = k + 1 < ep.terrain_bias.length ? ep.terrain_bias[k + 1][0] : ep.end_s;
    el('rect', { x: tx(tb[0]), y: b > 0 ? 40 - h : 40, width: Math.max(0.5, tx(next) - tx(tb[0])), height: h, fill: '#9ecae1' }, svg);
  });
  const rows = { pose_jump: 8, hidden_hazard: 14, graph_drop: 20, graph_delay: 26, graph_spurious: 32 };
  ep.disturbances.forEach(function (d) {
    const m = el('rect', { x: tx(d.t) - 2, y: rows[d.kind] - 3, width: 4, height: 6, fill: COLORS[d.kind] }, svg);
    const tip = el('title', {}, m); tip.textContent = d.kind + ' at ' + fmt(d.t, 1) + ' s';
  });
  ep.decisions.forEach(function (d, i) {
    if (i > 0 && ep.decisions[i - 1].chosen !== d.chosen) el('line', { x1: tx(d.t), y1: 62, x2: tx(d.t), y2: 68, stroke: d.chosen === 'global' ? '#2ca02c' : '#17becf', 'stroke-width': 1 }, svg);
  });
  if (ep.failure) el('line', { x1: tx(ep.failure.t), y1: 2, x2: tx(ep.failure.t), y2: 60, stroke: '#d00', 'stroke-width': 2, id: 'failure-line' }, svg);
  layers.cursor = el('line', { x1: 10, y1: 0, x2: 10, y2: 70, stroke: '#000', 'stroke-width': 1 }, svg);
  svg.onclick = function (e) { const r = svg.getBoundingClientRect(); setTime(Math.max(0, ((e.clientX - r.left) / r.width * 1000 - 10) / 980 * ep.end_s)); };
}
function listEvents() {
  const box = $('events');
  box.innerHTML = '';
  ep.disturbances.forEach(function (d) {
    const div = document.createElement('div');
    let what = d.kind.replace('_', ' ');
    if (d.kind === 'pose_jump') what += ' by (' + fmt(d.dx, 2) + ', ' + fmt(d.dy, 2) + ') m, ' + fmt(d.dtheta, 2) + ' rad';
    if (d.kind === 'hidden_hazard') what += ' within ' + d.radius_m + ' m of (' + fmt(d.x, 1) + ', ' + fmt(d.y, 1) + ')';
    if (d.kind === 'graph_spurious') what += ' at (' + fmt(d.x, 1) + ', ' + fmt(d.y, 1) + ')';
    if (d.kind === 'graph_delay') what += ' for ' + d.hold_s + ' s';
    div.innerHTML = '<span class="sw" style="background:' + COLORS[d.kind] + '"></span>' + fmt(d.t, 1) + ' s: ' + what;
    div.style.cursor = 'pointer';
    div.onclick = function () { setTime(d.t + 0.05); };
    box.appendChild(div);
  });
  if (ep.failure) {
    const div = document.createElement('div');
    div.id = 'failure-note';
    div.textContent = fmt(ep.failure.t, 1) + ' s: ' + ep.failure.kind + ' at (' + fmt(ep.failure.x, 1) + ', ' + fmt(ep.failure.y, 1) + ')';
    div.onclick = function () { setTime(ep.failure.t); };
    box.appendChild(div);
  }
}

function sampleAt(t) {
  const ts = ep.samples.t;
  let lo = 0, hi = ts.length - 1;
  if (hi < 0) return -1;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (ts[mid] <= t) lo = mid; else hi = mid - 1; }
  return lo;
}
function decisionAt(t) {
  let k = -1;
  for (let i = 0; i < ep.decisions.length; ++i) { if (ep.decisions[i].t <= t + 1e-9) k = i; else break; }
  return k;
}
function triangle(x, y, th, s) {
  const c = Math.cos(th), sn = Math.sin(th);
  const p = [[0.5, 0], [-0.35, 0.3], [-0.35, -0.3]].map(function (q) { return [x + s * (c * q[0] - sn * q[1]), y + s * (sn * q[0] + c * q[1])]; });
  return pairs(p);
}

function drawCoverage(t) {
  const cells = ep.coverage.cells;
  let n = 0;
  while (n < cells.length && cells[n][1] <= t) ++n;
  if (n === coverN) return;
  coverN = n;
  const img = gridImage(ep.coverage, function (ctx, at) {
    ctx.fillStyle = '#9cc9ff';
    for (let i = 0; i < n; ++i) { const p = at(cells[i][0]); ctx.fillRect(p[0], p[1], 1, 1); }
  });
  layers.coverImage.setAttribute('href', img.toDataURL());
}

function drawDecision(k) {
  layers.irm.innerHTML = '';
  layers.path.innerHTML = '';
  const d = k >= 0 ? ep.decisions[k] : null;
  document.body.dataset.cycle = k;
  const cells = ['U', 'h', 'J', 'D', 'P'];
  for (const pol of ['local', 'global'])
    for (const c of cells) {
      const td = $('term-' + pol + '-' + c);
      td.textContent = d ? fmt(d[pol][c]) : '-';
      td.className = d && d.chosen === pol ? 'chosen' : '';
    }
  $('dec-index').textContent = d ? (k + 1) + ' of ' + ep.decisions.length : '-';
  $('dec-time').textContent = d ? fmt(d.t, 1) + ' s' : '-';
  $('dec-chosen').textContent = d ? d.chosen : '-';
  $('dec-reason').textContent = d ? d.reason : '-';
  if (!d) return;
  const irm = d.irm || {};
  const nodes = irm.nodes || [];
  for (const e of irm.edges || []) {
    const a = nodes[e[0]], b = nodes[e[1]];
    el('line', { x1: a[0], y1: -a[1], x2: b[0], y2: -b[1], stroke: '#2ca02c', 'stroke-width': 0.05, opacity: 0.6 }, layers.irm);
  }
  for (const n of nodes) el('circle', { cx: n[0], cy: -n[1], r: 0.12, fill: '#2ca02c' }, layers.irm);
  for (const f of d.frontiers) el('rect', { x: f[0] - 0.22, y: -f[1] - 0.22, width: 0.44, height: 0.44, fill: '#ffd700', stroke: '#7a6500', 'stroke-width': 0.04 }, layers.irm);
  if (d.path.length) el('polyline', { points: pairs(d.path), fill: 'none', stroke: d.chosen === 'global' ? '#2ca02c' : '#d633ff', 'stroke-width': 0.14, opacity: 0.85, id: 'chosen-path' }, layers.path);
}

function setTime(t) {
  if (!ep) return;
  now = Math.max(0, Math.min(t, ep.end_s));
  $('slider').value = now;
  $('clock').textContent = fmt(now, 1) + ' / ' + fmt(ep.end_s, 1) + ' s';
  document.body.dataset.time = now.toFixed(1);
  const s = ep.samples, i = sampleAt(now);
  if (i >= 0) {
    let a = '', b = '';
    for (let k = 0; k <= i; ++k) { a += s.x[k] + ',' + (-s.y[k]) + ' '; b += s.ex[k] + ',' + (-s.ey[k]) + ' '; }
    layers.trueTrail.setAttribute('points', a);
    layers.estTrail.setAttribute('points', b);
    layers.truePose.setAttribute('points', triangle(s.x[i], s.y[i], s.th[i], 1.2));
    layers.estPose.setAttribute('points', triangle(s.ex[i], s.ey[i], s.eth[i], 1.2));
    $('covered').textContent = fmt(s.cov[i], 1) + ' m2';
    $('pose-error').textContent = fmt(Math.hypot(s.x[i] - s.ex[i], s.y[i] - s.ey[i]), 2) + ' m';
  }
  drawCoverage(now);
  drawDecision(decisionAt(now));
  for (const d of ep.disturbances) {
    if (d.el) d.el.style.display = (d.t <= now && (d.kind !== 'graph_spurious' || now < d.t + 30)) ? '' : 'none';
    if (d.at) d.at.style.display = d.t <= now ? '' : 'none';
  }
  if (layers.failure) layers.failure.style.display = now >= ep.failure.t - 1e-9 ? '' : 'none';
  layers.cursor.setAttribute('x1', tx(now));
  layers.cursor.setAttribute('x2', tx(now));
}

function frame(ts) {
  if (!playing) return;
  if (lastFrame) setTime(now + (ts - lastFrame) / 1000 * speed);
  lastFrame = ts;
  if (now >= ep.end_s) { playing = false; $('play').textContent = 'Play'; return; }
  requestAnimationFrame(frame);
}
$('play').addEventListener('click', function () {
  playing = !playing;
  $('play').textContent = playing ? 'Pause' : 'Play';
  if (playing) { if (now >= ep.end_s) setTime(0); lastFrame = 0; requestAnimationFrame(frame); }
});
$('slider').addEventListener('input', function () { setTime(parseFloat($('slider').value)); });
$('speed').addEventListener('change', function () { speed = parseFloat($('speed').value); });

// #entry=N selects a table row; #t=SECONDS or #cycle=K (1-based) sets the time; #kind=K
// filters the table and #sort=COLUMN (with #desc=1) sorts it.
const hash = new URLSearchParams(location.hash.slice(1));
if (hash.has('sort')) { sortCol = hash.get('sort'); sortDir = hash.get('desc') === '1' ? -1 : 1; }
buildTable();
if (hash.has('kind') && entries.length > 1) { kindFilter = hash.get('kind'); $('kind-filter').value = kindFilter; renderRows(); }
select(Math.min(entries.length - 1, Math.max(0, parseInt(hash.get('entry') || '0', 10) || 0)));
if (hash.has('cycle') && ep.decisions.length) setTime(ep.decisions[Math.min(ep.decisions.length, Math.max(1, parseInt(hash.get('cycle'), 10))) - 1].t);
else if (hash.has('t')) setTime(parseFloat(hash.get('t')));
else setTime(ep.failure ? ep.failure.t : 0);
document.body.dataset.ready = '1';
})();
)JS";

std::string EscapeHtml(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '<') out += "&lt;";
    else if (ch == '>') out += "&gt;";
    else if (ch == '&') out += "&amp;";
    else if (ch == '"') out += "&quot;";
    else out += ch;
  }
  return out;
}

}  // namespace

std::string ViewerPage(const std::string& title, const std::vector<ViewerEntry>& entries, const std::vector<std::string>& columns) {
  if (entries.empty()) throw std::invalid_argument("ViewerPage: no episode");
  nlohmann::json data = {{"entries", nlohmann::json::array()}, {"columns", nlohmann::json::array()}};
  if (!columns.empty()) data["columns"] = columns;
  else
    for (auto it = entries[0].row.begin(); it != entries[0].row.end(); ++it) data["columns"].push_back(it.key());
  for (const auto& e : entries) data["entries"].push_back({{"row", e.row}, {"episode", e.episode}});
  std::string json = data.dump();
  // Inside <script>, "</" could end the element: JSON allows "<\/" for it.
  for (std::size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 3)) json.replace(at, 2, "<\\/");
  std::string page;
  page.reserve(json.size() + 40000);
  page += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + EscapeHtml(title) + "</title>\n<style>";
  page += kStyle;
  page += "</style></head>\n<body>\n<h1>" + EscapeHtml(title) + "</h1>\n";
  page += R"HTML(<div><select id="kind-filter"><option value="">every kind</option></select></div>
<div id="table-box"><table class="clusters"><thead><tr id="table-head"></tr></thead><tbody id="table-body"></tbody></table></div>
<div id="title-line"></div>
<div id="controls"><button id="play">Play</button>
<input id="slider" type="range" min="0" max="1" step="0.1" value="0">
<span id="clock"></span> <button id="zoom">Whole world</button>
<label>speed <select id="speed"><option value="1">1x</option><option value="2">2x</option><option value="4" selected>4x</option>
<option value="10">10x</option><option value="20">20x</option><option value="50">50x</option></select></label></div>
<div id="main"><div id="map-box"><svg id="map" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10" preserveAspectRatio="xMidYMid meet"></svg></div>
<div id="side">
<div>planning cycle <b id="dec-index">-</b> at <span id="dec-time">-</span>: chose <b id="dec-chosen">-</b> (<span id="dec-reason">-</span>)</div>
<table id="terms"><tr><th>Algorithm 1</th><th>local</th><th>global</th></tr>
<tr><td>U (utility, eq. 2)</td><td id="term-local-U"></td><td id="term-global-U"></td></tr>
<tr><td>h (history)</td><td id="term-local-h"></td><td id="term-global-h"></td></tr>
<tr><td>J (CVaR risk)</td><td id="term-local-J"></td><td id="term-global-J"></td></tr>
<tr><td>D (discrepancy)</td><td id="term-local-D"></td><td id="term-global-D"></td></tr>
<tr><td>P&#770; = h / (J D)</td><td id="term-local-P"></td><td id="term-global-P"></td></tr></table>
<div>covered <b id="covered">-</b>, pose error <b id="pose-error">-</b></div>
<div class="legend"><span><i class="sw" style="background:#1f77b4"></i>true pose</span><span><i class="sw" style="background:#ff7f0e"></i>estimate</span>
<span><i class="sw" style="background:#9cc9ff"></i>covered</span><span><i class="sw" style="background:#2ca02c"></i>global IRM</span>
<span><i class="sw" style="background:#ffd700"></i>frontier</span><span><i class="sw" style="background:#d633ff"></i>local path</span>
<span><i class="sw" style="background:#c8c8c8"></i>solid or unreachable</span><span><i class="sw" style="background:#e6a23c"></i>terrain risk</span>
<span><i class="sw" style="background:#4b0055"></i>lethal ground</span></div>
<h3 style="margin:8px 0 2px;font-size:14px">disturbances</h3>
<div class="legend"><span><i class="sw" style="background:#d62728"></i>pose jump</span><span><i class="sw" style="background:#6a0dad"></i>hidden hazard</span>
<span><i class="sw" style="background:#ff7f0e"></i>graph drop</span><span><i class="sw" style="background:#8c564b"></i>graph delay</span>
<span><i class="sw" style="background:#e6b800"></i>spurious frontier</span><span><i class="sw" style="background:#9ecae1"></i>terrain bias</span></div>
<div id="events"></div></div></div>
<svg id="timeline" xmlns="http://www.w3.org/2000/svg" preserveAspectRatio="none"></svg>
<script type="application/json" id="data">)HTML";
  page += json;
  page += "</script>\n<script>";
  page += kScript;
  page += "</script>\n</body></html>\n";
  return page;
}

void WriteViewerPage(const std::string& path, const std::string& title, const std::vector<ViewerEntry>& entries,
                     const std::vector<std::string>& columns) {
  const std::string page = ViewerPage(title, entries, columns);
  sim::WriteFileAtomic(path, [&](std::ostream& out) { out << page; });
}

}  // namespace mldm::search
