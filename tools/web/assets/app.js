// afsd-web's page: the live state from /api/state and the /api/events stream (docs/web.md), plain
// JavaScript and SVG, nothing loaded from elsewhere.
'use strict';

const SVG_NS = 'http://www.w3.org/2000/svg';
const HISTORY_S = 300;       // the graphs' window
const HISTORY_STEP_S = 0.25; // one graph point per this much time
const STALE_S = 2.0;         // no setpoint for this long: the link shows as stale

const view = { setpoint: null, prediction: null, loop_health: null, configuration: null, drives: {} };
const history = [];
let info = { commands_allowed: false, token_header: 'X-Afsd-Token' };
let map = null;            // the placement of the map shown (/api/map without its svg)
let mapUrl = null;
let mapLoading = false;
let demCount = -1;
let lastSetpointMs = 0;
let renderPending = false;

const $ = (id) => document.getElementById(id);
const fixed = (v, digits) => (typeof v === 'number' && isFinite(v) ? v.toFixed(digits) : '-');
const text = (id, value) => { const e = $(id); if (e.textContent !== value) e.textContent = value; };

async function getJson(path) {
  const r = await fetch(path, { cache: 'no-store' });
  if (!r.ok) throw new Error(path + ': HTTP ' + r.status);
  return r.json();
}

// What the daemon is doing: its lifecycle from the setpoint, and within running what the clamp says.
function lifecycle(s) {
  if (!s) return ['waiting for the daemon', 'stale'];
  switch (s.lifecycle) {
    case 'booting': return ['booting the drives', 'warn'];
    case 'enabling': return ['enabling the drives', 'warn'];
    case 'safe_stop': return ['safe stop', 'bad'];
    case 'stopping': return ['stopping', 'warn'];
    case 'stopped': return ['stopped', 'stale'];
    case 'failed': return ['failed', 'bad'];
  }
  if (s.clamp_reason === 'jam_clearing') return ['clearing a jam', 'warn'];
  if (!s.enabled) return ['running, disabled', ''];
  if (s.clamp_reason === 'sequencing') return ['sequencing', 'warn'];
  return ['running', 'ok'];
}

function renderLive() {
  const s = view.setpoint;
  const [life, cls] = lifecycle(s);
  text('lifecycle', life);
  $('lifecycle').className = 'badge ' + cls;
  if (s) {
    text('omega-asked', fixed(s.omega_asked_rpm, 1));
    text('omega-cmd', fixed(s.omega_cmd_rpm, 1));
    text('omega-measured', fixed(s.omega_measured_rpm, 1));
    text('u-asked', fixed(s.u_asked_mm_s, 2));
    text('u-cmd', fixed(s.u_cmd_mm_s, 2));
    text('u-measured', fixed(s.u_measured_mm_s, 2));
    text('clamp', s.clamp_reason);
    text('omega-limit', fixed(s.omega_limit_rpm, 1));
    text('gap', fixed(s.gap_mm, 2));
    text('target-mode', s.target_mode === 'mfr' ? 'MFR ' + fixed(s.mfr_target_g_s, 3) + ' g/s' : s.target_mode);
  }
  const p = view.prediction;
  if (p) {
    text('powder', p.powder_name);
    text('mfr', fixed(p.mfr_g_s, 3));
    text('nmfr', fixed(p.nmfr_mm_s, 2));
    text('deposited', fixed(p.deposited_g, 2));
    text('deposited-per-mm', fixed(p.deposited_g_per_mm, 4));
    text('travel', fixed(p.travel_mm, 1));
    text('omega-jam', fixed(p.omega_jam_rpm, 1));
    text('omega-knee', fixed(p.omega_knee_rpm, 1));
    text('model-version', String(p.model_version));
    renderGauge(p);
  }
  renderDrives();
  renderHealth();
  renderLivePoint();
  const stale = Date.now() - lastSetpointMs > STALE_S * 1000;
  text('link', stale ? 'no data' : 'live');
  $('link').className = 'badge ' + (stale ? 'stale' : 'ok');
}

function svg(tag, attrs, parent) {
  const e = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

// RF against RF_crit: a half dial from 0 to 1.5 RF_crit, red beyond RF_crit.
function renderGauge(p) {
  const g = $('rf-gauge');
  g.replaceChildren();
  const cx = 110, cy = 110, r = 90;
  const full = 1.5 * p.rf_crit;
  const at = (f) => { const a = Math.PI * (1 - Math.min(Math.max(f, 0), 1)); return [cx + r * Math.cos(a), cy - r * Math.sin(a)]; };
  const arc = (f0, f1, colour) => {
    const [x0, y0] = at(f0), [x1, y1] = at(f1);
    svg('path', { d: `M ${x0} ${y0} A ${r} ${r} 0 0 1 ${x1} ${y1}`, stroke: colour, 'stroke-width': 14, fill: 'none' }, g);
  };
  arc(0, 1 / 1.5, '#9c9');
  arc(1 / 1.5, 1, '#e99');
  const rf = typeof p.rf === 'number' ? p.rf : full;  // null: nothing taken away, off the scale
  const [nx, ny] = at(rf / full);
  svg('line', { x1: cx, y1: cy, x2: nx, y2: ny, stroke: '#000', 'stroke-width': 3, id: 'rf-needle' }, g);
  const label = svg('text', { x: cx, y: cy + 16, 'text-anchor': 'middle', 'font-size': 14 }, g);
  label.textContent = `RF ${fixed(p.rf, 2)} / RF_crit ${fixed(p.rf_crit, 2)}  margin ${fixed(100 * p.margin, 0)} %`;
}

function renderDrives() {
  const body = $('drives').tBodies[0];
  const rows = Object.values(view.drives).sort((a, b) => a.node_id - b.node_id).map((d) => {
    const tr = document.createElement('tr');
    tr.dataset.node = d.node_id;
    const cells = [d.node_id, d.role, d.cia402_state, fixed(d.velocity_rpm, 1), fixed(d.velocity_target_rpm, 1),
      fixed(d.torque_percent, 1), d.heartbeat_ok ? 'ok' : 'LOST', d.error_code ? d.alarm_name || d.error_code : ''];
    for (const c of cells) { const td = document.createElement('td'); td.textContent = c; tr.appendChild(td); }
    return tr;
  });
  body.replaceChildren(...rows);
}

function renderHealth() {
  const h = view.loop_health;
  if (!h) return;
  text('health', `period ${fixed(h.period_us, 0)} us, wake latency mean/p99/max ${fixed(h.wake_latency_mean_us, 1)}/` +
    `${fixed(h.wake_latency_p99_us, 1)}/${fixed(h.wake_latency_max_us, 1)} us, overruns ${h.overruns} of ${h.cycles} ` +
    `cycles, bus ${h.bus_state}, ${h.sched_policy} ${h.sched_priority}, dropped: ${h.pdo_length_errors} PDOs, ` +
    `${h.implausible_samples} implausible, ${h.emcy_junk} EMCYs, ${h.dds_dropped_samples} DDS`);
}

// A graph point from a setpoint (and the newest prediction), or from /api/history's point.
function point(s, p) {
  return { t: s.time_unix_ns / 1e9, oa: s.omega_asked_rpm, oc: s.omega_cmd_rpm, om: s.omega_measured_rpm,
    ua: s.u_asked_mm_s, uc: s.u_cmd_mm_s, um: s.u_measured_mm_s,
    rf: p && typeof p.rf === 'number' ? p.rf : null, rfc: p && typeof p.rf_crit === 'number' ? p.rf_crit : null };
}

function record() {
  const s = view.setpoint;
  if (!s) return;
  const e = point(s, view.prediction);
  if (history.length > 0 && e.t - history[history.length - 1].t < HISTORY_STEP_S) return;
  history.push(e);
  while (history.length > 0 && e.t - history[0].t > HISTORY_S) history.shift();
}

// One rolling graph: series [key, colour, label] against time over the last HISTORY_S seconds.
function graph(id, title, series) {
  const g = $(id);
  g.replaceChildren();
  const w = 600, h = 160, left = 40, bottom = 145, top = 18;
  let hi = 0;
  for (const e of history) for (const [k] of series) if (e[k] !== null && e[k] > hi) hi = e[k];
  hi = hi > 0 ? hi * 1.1 : 1;
  // The daemon's clock: the newest setpoint's time, moving on between samples.
  const now = view.setpoint && lastSetpointMs
    ? view.setpoint.time_unix_ns / 1e9 + (Date.now() - lastSetpointMs) / 1000 : Date.now() / 1000;
  const px = (t) => left + (1 - (now - t) / HISTORY_S) * (w - left - 5);
  const py = (v) => bottom - (v / hi) * (bottom - top);
  svg('rect', { x: left, y: top, width: w - left - 5, height: bottom - top, fill: 'none', stroke: '#ccc' }, g);
  const label = svg('text', { x: left, y: 13, 'font-size': 12 }, g);
  label.textContent = title + ' (0 - ' + hi.toPrecision(3) + ', last ' + HISTORY_S / 60 + ' min)';
  series.forEach(([k, colour, name], i) => {
    const points = history.filter((e) => e[k] !== null).map((e) => `${px(e.t).toFixed(1)},${py(e[k]).toFixed(1)}`);
    if (points.length > 1) svg('polyline', { points: points.join(' '), fill: 'none', stroke: colour, 'stroke-width': 1.5 }, g);
    const key = svg('text', { x: w - 200 + i * 65, y: 13, 'font-size': 11, fill: colour }, g);
    key.textContent = name;
  });
}

function renderGraphs() {
  graph('graph-omega', 'omega, rpm', [['oa', '#999', 'asked'], ['oc', '#1f77b4', 'cmd'], ['om', '#d62728', 'measured']]);
  graph('graph-u', 'U, mm/s', [['ua', '#999', 'asked'], ['uc', '#1f77b4', 'cmd'], ['um', '#d62728', 'measured']]);
  graph('graph-rf', 'RF', [['rf', '#1f77b4', 'RF'], ['rfc', '#d62728', 'RF_crit']]);
}

// The map for the model in use: fetched again when the powder, gap or coefficients change, or a
// DEM point arrives.
function mapIsCurrent() {
  const p = view.prediction;
  if (!map || !p) return false;
  const same = (a, b) => a === b || (typeof a === 'number' && typeof b === 'number' && Math.abs(a - b) < 1e-9);
  return map.powder === p.powder_name && same(map.gap_mm, p.gap_mm) && same(map.rf_crit, p.rf_crit) &&
    same(map.phi_gap, p.phi_gap) && same(map.phi_screw_eta, p.phi_screw_eta) && map.dem_count === demCount;
}

async function refreshMap() {
  if (mapLoading || !view.prediction || !view.configuration || mapIsCurrent()) return;
  mapLoading = true;
  try {
    const j = await getJson('/api/map');
    const url = URL.createObjectURL(new Blob([j.svg], { type: 'image/svg+xml' }));
    $('map-image').setAttribute('href', url);
    if (mapUrl) URL.revokeObjectURL(mapUrl);
    mapUrl = url;
    delete j.svg;
    j.dem_count = demCount;
    map = j;
    renderLivePoint();
  } catch (e) {
    console.log(e);
  } finally {
    mapLoading = false;
  }
}

function place(circle, u, omega) {
  const a = map.plot_area_px;
  const fx = (u - map.x.min) / (map.x.max - map.x.min);
  const fy = (omega - map.y.min) / (map.y.max - map.y.min);
  const clamp = (f) => Math.min(Math.max(f, 0), 1);
  circle.setAttribute('cx', (a.left + clamp(fx) * (a.right - a.left)).toFixed(1));
  circle.setAttribute('cy', (a.bottom - clamp(fy) * (a.bottom - a.top)).toFixed(1));
  circle.setAttribute('visibility', 'visible');
}

function renderLivePoint() {
  const s = view.setpoint;
  if (!map || !s) return;
  place($('live-point'), s.u_measured_mm_s, s.omega_measured_rpm);
  place($('live-cmd'), s.u_cmd_mm_s, s.omega_cmd_rpm);
}

function clock(ns) { return new Date(ns / 1e6).toLocaleTimeString(); }
function hex(code) { return '0x' + code.toString(16).toUpperCase().padStart(4, '0'); }

async function refreshAlarms() {
  const j = await getJson('/api/alarms');
  const rows = j.active.map((a) => {
    const tr = document.createElement('tr');
    tr.className = a.severity;
    tr.dataset.code = hex(a.code);
    for (const c of [clock(a.time_unix_ns), a.severity, hex(a.code), a.source, (a.field ? a.field + ': ' : '') + a.message]) {
      const td = document.createElement('td');
      td.textContent = c;
      td.className = 'text';
      tr.appendChild(td);
    }
    const td = document.createElement('td');
    if (info.commands_allowed) {
      const b = document.createElement('button');
      b.textContent = 'acknowledge';
      b.className = 'ack';
      b.addEventListener('click', () => command({ command: 'ack-alarm', code: a.code }));
      td.appendChild(b);
    }
    tr.appendChild(td);
    return tr;
  });
  $('alarms').tBodies[0].replaceChildren(...rows);
  $('no-alarms').hidden = rows.length > 0;
}

async function refreshDem() {
  const list = await getJson('/api/dem');
  demCount = list.length;
  const rows = list.slice(-20).reverse().map((d) => {
    const tr = document.createElement('tr');
    for (const c of [d.case_id, d.worker_name, fixed(d.u_mm_s, 1), fixed(d.omega_rpm, 1), fixed(d.gap_mm, 2),
      fixed(d.mfr_g_s, 3), fixed(d.mfr_eq12_g_s, 3), fixed(d.phi_cell1_mean, 3), d.jammed ? 'JAMMED' : 'free']) {
      const td = document.createElement('td');
      td.textContent = c;
      tr.appendChild(td);
    }
    return tr;
  });
  $('dem').tBodies[0].replaceChildren(...rows);
  refreshMap();
}

// Sends one command with the token; shows the daemon's reply, or why there was none.
async function command(body) {
  const reply = $('reply');
  reply.className = '';
  reply.textContent = 'sending ' + body.command + ' ...';
  try {
    const r = await fetch('/api/command', {
      method: 'POST',
      headers: { 'Content-Type': 'application/json', [info.token_header]: $('token').value },
      body: JSON.stringify(body),
    });
    const j = await r.json();
    if (r.ok && j.accepted) {
      reply.textContent = body.command + ': accepted';
      reply.className = 'accepted';
    } else if (r.ok) {
      reply.textContent = body.command + ': rejected: ' + (j.field ? j.field + ': ' : '') + j.reason;
      reply.className = 'rejected';
    } else {
      reply.textContent = body.command + ': refused (HTTP ' + r.status + '): ' + j.error;
      reply.className = 'rejected';
    }
  } catch (e) {
    reply.textContent = body.command + ': ' + e;
    reply.className = 'rejected';
  }
}

function setupControls() {
  $('controls').hidden = false;
  $('btn-enable').addEventListener('click', () => command({ command: 'enable' }));
  $('btn-disable').addEventListener('click', () => command({ command: 'disable' }));
  $('btn-clear-jam').addEventListener('click', () => command({ command: 'clear-jam' }));
  $('set-form').addEventListener('submit', (ev) => {
    ev.preventDefault();
    const body = { command: 'set' };
    for (const [id, key] of [['set-omega', 'omega_rpm'], ['set-mfr', 'mfr_g_s'], ['set-u', 'u_mm_s']]) {
      if ($(id).value !== '') body[key] = Number($(id).value);
    }
    command(body);
  });
}

function scheduleRender() {
  if (renderPending) return;
  renderPending = true;
  setTimeout(() => { renderPending = false; renderLive(); refreshMap(); }, 100);
}

function apply(sample) {
  switch (sample.topic) {
    case 'setpoint': view.setpoint = sample; lastSetpointMs = Date.now(); record(); break;
    case 'prediction': view.prediction = sample; break;
    case 'loop_health': view.loop_health = sample; break;
    case 'configuration': view.configuration = sample; break;
    case 'drive_state': view.drives[sample.node_id] = sample; break;
    case 'alarm': refreshAlarms(); return;
    case 'dem_result': refreshDem(); return;
    default: return;
  }
  scheduleRender();
}

async function start() {
  info = await getJson('/api/info');
  text('mode', info.commands_allowed ? 'commands allowed' : 'read-only');
  if (info.commands_allowed) setupControls();
  const events = new EventSource('/api/events');
  events.onmessage = (ev) => apply(JSON.parse(ev.data));
  const s = await getJson('/api/state');
  for (const k of ['setpoint', 'prediction', 'loop_health', 'configuration']) if (s[k]) view[k] = s[k];
  if (s.setpoint && s.setpoint_age_s < STALE_S) lastSetpointMs = Date.now() - 1000 * s.setpoint_age_s;
  for (const d of s.drives) view.drives[d.node_id] = d;
  for (const h of await getJson('/api/history')) history.push(point(h, h));
  history.sort((a, b) => a.t - b.t);  // the stream's first points came while the history loaded
  await refreshAlarms();
  await refreshDem();
  renderLive();
  renderGraphs();
  // The graphs once a second (the values as they come, above); the stale badge moves without samples.
  setInterval(() => { renderLive(); renderGraphs(); }, 1000);
}

start();
