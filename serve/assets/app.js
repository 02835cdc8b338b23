// The page of nigori serve: the live frame, plots of the diagnostics, the branch tree and the
// controls. Every control sends the command the shell would run (POST /api/command), so the
// page and `nigori shell` act on one session in the same way. Updates come as server-sent
// events (/api/events) carrying the whole state.
'use strict';

const params = new URLSearchParams(location.search);
const token = params.get('token');
const $ = (id) => document.getElementById(id);

/** The API path with the token (EventSource and img cannot send headers). */
function api(path, query = {}) {
  const q = new URLSearchParams(query);
  if (token) q.set('token', token);
  const s = q.toString();
  return path + (s ? '?' + s : '');
}

let state = null;          // the last state from the server
const view = { box: null, plot: null, natural: null, fitted: null }; // frame geometry
let frameBusy = false, frameAgain = false, lastFrameAt = 0;
const rowsOf = { branch: null, epoch: -1, header: [], rows: [] };
let keys = [];             // settable keys of the current branch
let depositAt = 0;

// ---- commands --------------------------------------------------------------------------

/** Sends a command line; with wait (s) the answer carries its outcome and output. */
async function command(line, wait = 0) {
  const r = await fetch(api('/api/command', wait ? { wait } : {}), { method: 'POST', body: line, headers: { 'X-Nigori-Request': '1' } });
  const answer = await r.json().catch(() => ({ error: r.statusText }));
  if (!r.ok) throw new Error(answer.error || r.statusText);
  return answer;
}

/** A word for the shell's splitter: quoted where it needs it. */
function word(w) {
  if (w !== '' && !/[\s'"#]/.test(w)) return w;
  return w.includes("'") ? '"' + w + '"' : "'" + w + "'";
}

function show(el, text, error) {
  el.textContent = text;
  el.classList.toggle('error', !!error);
}

async function run(line, out) {
  try {
    const a = await command(line, 60);
    if (out) show(out, a.output || a.state, a.state === 'failed');
    return a;
  } catch (e) {
    if (out) show(out, e.message, true);
    return null;
  }
}

// ---- state -----------------------------------------------------------------------------

function currentBranch() {
  return state ? state.branches.find((b) => b.current) : null;
}

function fillSelect(sel, values, keep) {
  const old = keep ? sel.value : null;
  const same = sel.options.length === values.length &&
    values.every((v, i) => sel.options[i].value === (v.value ?? v));
  if (!same) {
    sel.innerHTML = '';
    for (const v of values) {
      const o = document.createElement('option');
      o.value = v.value ?? v;
      o.textContent = v.label ?? v;
      sel.appendChild(o);
    }
  }
  if (old !== null && values.some((v) => (v.value ?? v) === old)) sel.value = old;
}

function onState(s) {
  const first = state === null;
  const before = currentBranch();
  state = s;
  document.body.classList.toggle('readonly', s.readOnly);
  $('readOnlyBadge').hidden = !s.readOnly;
  const b = currentBranch();
  $('branchName').textContent = b ? b.name : '-';
  if (b) $('downloadMovie').href = api('/api/movie.mp4', { branch: b.name });
  $('caseName').textContent = b && b.case ? b.case : (s.mode === 'watch' ? 'watching' : '');
  $('simTime').textContent = b ? b.time.toFixed(4) : '-';
  $('simStep').textContent = b ? b.step : '-';
  $('simDt').textContent = b && b.dt ? b.dt.toExponential(3) : '-';
  const rs = $('runState');
  rs.textContent = s.running ? 'running: ' + s.running + (s.queued ? ' (+' + s.queued + ')' : '') : 'idle';
  rs.className = s.running ? 'running' : 'idle';
  if (first) {
    fillSelect($('field'), s.fields, false);
    $('field').value = s.fields.includes('concentration') && b && b.sediment ? 'concentration' : 'velocity';
    fillSelect($('colormap'), s.colormaps, false);
    $('colormap').value = 'viridis';
    if (b && b.end) $('runUntil').value = b.end;
  }
  const names = s.branches.map((x) => x.name);
  fillSelect($('diffA'), names, true);
  fillSelect($('diffB'), names, true);
  if ($('diffB').value === $('diffA').value && names.length > 1) $('diffB').value = names.find((n) => n !== $('diffA').value);
  fillSelect($('branchFrom'), [{ value: '', label: 'the current state' }]
    .concat(s.checkpoints.map((c) => ({ value: c.name, label: 'checkpoint ' + c.name }))), true);
  drawTree(s);
  drawConsole(s);
  if (!before || !b || before.name !== b.name || before.step !== b.step) wantFrame();
  updateRows();
  for (const id of ['plotSediment', 'plotDeposit']) $(id).parentElement.hidden = !(b && b.sediment);
  if (b && b.sediment && Date.now() - depositAt > 2000) updateDeposit();
  if (first || (before && b && before.name !== b.name) || !s.running) loadKeys();
}

function drawTree(s) {
  const el = $('tree');
  const children = {};
  for (const b of s.branches) (children[b.fromBranch] = children[b.fromBranch] || []).push(b);
  const byBranch = {};
  for (const c of s.checkpoints) (byBranch[c.branch] = byBranch[c.branch] || []).push(c);
  const ul = (list) => {
    const u = document.createElement('ul');
    for (const b of list) {
      const li = document.createElement('li');
      const node = document.createElement('span');
      node.className = 'node' + (b.current ? ' current' : '');
      node.textContent = b.name + '  t = ' + b.time.toFixed(3) + ' s, step ' + b.step;
      node.title = b.origin + (s.readOnly ? '' : '\n(click to switch to it)');
      node.dataset.branch = b.name;
      if (!s.readOnly) node.onclick = () => run('switch ' + word(b.name));
      li.appendChild(node);
      if (b.hash) {
        const h = document.createElement('span');
        h.className = 'hash';
        h.textContent = ' ' + b.hash;
        li.appendChild(h);
      }
      if (b.fromCheckpoint || b.changes.length) {
        const c = document.createElement('div');
        c.className = 'changes';
        c.textContent = (b.fromCheckpoint ? 'from ' + b.fromCheckpoint + '; ' : '') +
          b.changes.map((k) => k.path + ': ' + (k.before || '(unset)') + ' \u2192 ' + (k.after || '(unset)')).join('; ');
        li.appendChild(c);
      }
      for (const c of byBranch[b.name] || []) {
        const d = document.createElement('div');
        d.className = 'ck';
        d.textContent = '\u25c6 ' + c.name + ' (t = ' + Number(c.time || 0).toFixed(3) + ' s, step ' + c.step + ')';
        d.title = 'state ' + (c.hash || '') + (c.file ? ', file ' + c.file : '');
        if (!s.readOnly && s.mode === 'live') {
          d.style.cursor = 'pointer';
          d.onclick = () => { $('branchFrom').value = c.name; $('branchNew').focus(); };
        }
        li.appendChild(d);
      }
      const kids = (children[b.name] || []).filter((k) => k.name !== b.name);
      if (kids.length) li.appendChild(ul(kids));
      u.appendChild(li);
    }
    return u;
  };
  const names = new Set(s.branches.map((b) => b.name));
  const roots = s.branches.filter((b) => !b.fromBranch || !names.has(b.fromBranch) || b.fromBranch === b.name);
  el.innerHTML = '';
  el.appendChild(ul(roots));
}

function drawConsole(s) {
  const el = $('console');
  const atEnd = el.scrollTop + el.clientHeight >= el.scrollHeight - 4;
  el.innerHTML = '';
  for (const c of s.console) {
    const d = document.createElement('div');
    d.className = c.state;
    const l = document.createElement('div');
    l.className = 'cmd';
    l.textContent = '> ' + c.line + (c.state === 'done' ? '' : '  [' + c.state + ']');
    const o = document.createElement('pre');
    o.textContent = c.output;
    d.append(l, o);
    el.appendChild(d);
  }
  if (atEnd) el.scrollTop = el.scrollHeight;
}

// ---- the frame -------------------------------------------------------------------------

function frameQuery() {
  const box = $('frameBox');
  const dpr = window.devicePixelRatio || 1;
  const q = {
    w: Math.max(16, Math.min(4096, Math.round(box.clientWidth * dpr))),
    h: Math.max(16, Math.min(4096, Math.round(box.clientHeight * dpr))),
    field: $('field').value || 'velocity',
    colormap: $('colormap').value || 'viridis',
    style: $('style').value,
  };
  const lo = parseFloat($('rangeLo').value), hi = parseFloat($('rangeHi').value);
  if (isFinite(lo) && isFinite(hi) && hi > lo) q.range = lo + ',' + hi;
  if (view.box) q.view = view.box.join(',');
  return q;
}

function wantFrame() {
  if (frameBusy) { frameAgain = true; return; }
  const wait = Math.max(0, 200 - (Date.now() - lastFrameAt));  // at most 5 frames a second
  frameBusy = true;
  setTimeout(drawFrame, wait);
}

async function drawFrame() {
  const q = frameQuery();
  lastFrameAt = Date.now();
  try {
    const r = await fetch(api('/api/frame.png', q));
    if (!r.ok) {
      const e = await r.json().catch(() => ({ error: r.statusText }));
      $('frameInfo').textContent = e.error;
      $('frameInfo').classList.add('error');
    } else {
      const blob = await r.blob();
      const img = $('frame');
      const url = URL.createObjectURL(blob);
      await new Promise((ok) => { img.onload = ok; img.onerror = ok; img.src = url; });
      if (img.dataset.url) URL.revokeObjectURL(img.dataset.url);
      img.dataset.url = url;
      img.dataset.step = r.headers.get('X-Nigori-Step');
      const v = (r.headers.get('X-Nigori-View') || '').split(',').map(Number);
      const p = (r.headers.get('X-Nigori-Plot') || '').split(',').map(Number);
      if (v.length === 4) view.fitted = v;
      if (p.length === 4) view.plot = p;
      view.natural = [img.naturalWidth, img.naturalHeight];
      $('frameInfo').classList.remove('error');
      $('frameInfo').textContent = r.headers.get('X-Nigori-Branch') + ', t = ' +
        Number(r.headers.get('X-Nigori-Time')).toFixed(4) + ' s (' + r.headers.get('X-Nigori-Seconds') + ' s to draw)';
      $('downloadFrame').href = api('/api/frame.png', Object.assign({}, q, { download: 1 }));
    }
  } catch (e) {
    $('frameInfo').textContent = e.message;
  }
  frameBusy = false;
  if (frameAgain) { frameAgain = false; wantFrame(); }
}

/** World metres per CSS pixel of the shown frame, and the world point under a CSS pixel. */
function frameMap(ev) {
  if (!view.fitted || !view.plot || !view.natural) return null;
  const img = $('frame');
  const rect = img.getBoundingClientRect();
  const s = Math.min(rect.width / view.natural[0], rect.height / view.natural[1]);
  const ox = rect.left + (rect.width - view.natural[0] * s) / 2;
  const oy = rect.top + (rect.height - view.natural[1] * s) / 2;
  const [x0, x1, y0, y1] = view.fitted;
  const [px, py, pw, ph] = view.plot;
  const mx = (x1 - x0) / (pw * s), my = (y1 - y0) / (ph * s);
  const at = ev ? [x0 + ((ev.clientX - ox) / s - px) * (x1 - x0) / pw,
    y1 - ((ev.clientY - oy) / s - py) * (y1 - y0) / ph] : null;
  return { mx, my, at };
}

function setupPanZoom() {
  const box = $('frameBox');
  let drag = null;
  box.addEventListener('mousedown', (ev) => {
    const m = frameMap(ev);
    if (!m) return;
    drag = { x: ev.clientX, y: ev.clientY, m, box: view.fitted.slice() };
    box.classList.add('dragging');
    ev.preventDefault();
  });
  window.addEventListener('mousemove', (ev) => {
    if (!drag) return;
    $('frame').style.transform = 'translate(' + (ev.clientX - drag.x) + 'px,' + (ev.clientY - drag.y) + 'px)';
  });
  window.addEventListener('mouseup', (ev) => {
    if (!drag) return;
    const dx = (ev.clientX - drag.x) * drag.m.mx, dy = (ev.clientY - drag.y) * drag.m.my;
    const [x0, x1, y0, y1] = drag.box;
    drag = null;
    box.classList.remove('dragging');
    if (dx !== 0 || dy !== 0) {
      view.box = [x0 - dx, x1 - dx, y0 + dy, y1 + dy];
      wantFrame();
    }
    setTimeout(() => { $('frame').style.transform = ''; }, 150);
  });
  box.addEventListener('wheel', (ev) => {
    const m = frameMap(ev);
    if (!m) return;
    ev.preventDefault();
    const f = Math.pow(1.2, ev.deltaY / 100);
    const [x0, x1, y0, y1] = view.fitted;
    const [cx, cy] = m.at;
    view.box = [cx + (x0 - cx) * f, cx + (x1 - cx) * f, cy + (y0 - cy) * f, cy + (y1 - cy) * f];
    wantFrame();
  }, { passive: false });
  $('resetView').onclick = () => { view.box = null; wantFrame(); };
  for (const id of ['field', 'colormap', 'style', 'rangeLo', 'rangeHi']) $(id).addEventListener('change', wantFrame);
  window.addEventListener('resize', wantFrame);
}

// ---- plots (Chart.js) ------------------------------------------------------------------

const colours = ['#23395d', '#e07a5f', '#3d9970', '#6a4c93', '#f2a541', '#118ab2'];
const charts = {};

function makeChart(id, title, xLabel, yLabel, y2Label) {
  const ticks = { callback: (v) => (Math.abs(v) < 1e-3 && v !== 0) || Math.abs(v) >= 1e4 ? Number(v).toExponential(1) : Number(Number(v).toPrecision(4)) };
  const scales = {
    x: { type: 'linear', title: { display: true, text: xLabel }, ticks },
    y: { title: { display: true, text: yLabel }, ticks },
  };
  if (y2Label) scales.y2 = { position: 'right', grid: { drawOnChartArea: false }, title: { display: true, text: y2Label }, ticks };
  charts[id] = new Chart($(id), {
    type: 'scatter',
    data: { datasets: [] },
    options: {
      animation: false, maintainAspectRatio: false, parsing: false, normalized: true,
      showLine: true, elements: { point: { radius: 0 }, line: { borderWidth: 1.5 } },
      plugins: { title: { display: true, text: title }, legend: { labels: { boxWidth: 12 } } },
      scales,
    },
  });
}

function setupCharts() {
  makeChart('plotFront', 'front', 'time (s)', 'x (m)');
  makeChart('plotFrontTf', 'front against t_f', 't_f (s)', 'x (m)');
  makeChart('plotSediment', 'sediment', 'time (s)', 'volume (m^3/m)', 'budget error');
  makeChart('plotEnergy', 'kinetic energy', 'time (s)', 'KE (J/m)');
  makeChart('plotSolver', 'time step and pressure solver', 'time (s)', 'dt (s)', 'PPE iterations');
  makeChart('plotDeposit', 'deposit along the bed', 'x (m)', 'kg/m^2');
}

function series(label, xs, ys, k, axis) {
  const data = [];
  for (let i = 0; i < xs.length; i++) if (isFinite(xs[i]) && isFinite(ys[i])) data.push({ x: xs[i], y: ys[i] });
  return { label, data, borderColor: colours[k % colours.length], backgroundColor: colours[k % colours.length], yAxisID: axis || 'y' };
}

function redrawPlots() {
  const h = rowsOf.header, rows = rowsOf.rows;
  const col = (name) => { const i = h.indexOf(name); return i < 0 ? null : rows.map((r) => r[i]); };
  const t = col('time');
  if (!t) return;
  const fronts = h.filter((n) => /front/.test(n) && n !== 't_f');
  charts.plotFront.data.datasets = fronts.map((n, k) => series(n, t, col(n), k));
  const tf = col('t_f');
  const hasTf = tf && tf.some(isFinite);
  charts.plotFrontTf.data.datasets = hasTf ? fronts.map((n, k) => series(n, tf, col(n), k)) : [];
  $('plotFrontTf').parentElement.hidden = !hasTf;  // only where the case sets a reference
  const sets = [];
  if (col('suspended_volume')) sets.push(series('suspended', t, col('suspended_volume'), 0));
  if (col('deposited_volume')) sets.push(series('deposited', t, col('deposited_volume'), 1));
  if (col('sediment_mass_error')) sets.push(series('budget error', t, col('sediment_mass_error'), 2, 'y2'));
  charts.plotSediment.data.datasets = sets;
  charts.plotEnergy.data.datasets = [series('kinetic_energy', t, col('kinetic_energy'), 0)];
  charts.plotSolver.data.datasets = [series('dt', t, col('dt'), 0), series('ppe_iterations', t, col('ppe_iterations'), 1, 'y2')];
  for (const c of Object.values(charts)) if (c !== charts.plotDeposit) c.update('none');
}

let rowsBusy = false;
async function updateRows() {
  const b = currentBranch();
  if (!b || rowsBusy) return;
  if (rowsOf.branch !== b.name || rowsOf.epoch !== b.rowsEpoch || b.rows < rowsOf.rows.length) {
    rowsOf.branch = b.name; rowsOf.epoch = b.rowsEpoch; rowsOf.rows = []; rowsOf.header = [];
  }
  if (b.rows === rowsOf.rows.length && rowsOf.header.length) return;
  rowsBusy = true;
  const asked = { branch: b.name, epoch: b.rowsEpoch, from: rowsOf.rows.length };
  try {
    const r = await fetch(api('/api/rows', { branch: asked.branch, from: asked.from }));
    // Rows of another branch or epoch than the plots now show (a switch meanwhile) are dropped.
    if (r.ok && rowsOf.branch === asked.branch && rowsOf.epoch === asked.epoch &&
        rowsOf.rows.length === asked.from) {
      const lines = (await r.text()).split('\n').filter((l) => l.length);
      if (lines.length) {
        rowsOf.header = lines[0].split(',');
        for (const l of lines.slice(1)) rowsOf.rows.push(l.split(',').map(Number));
        redrawPlots();
      }
    }
  } finally {
    rowsBusy = false;
  }
  const now = currentBranch();
  if (now && (now.name !== rowsOf.branch || now.rowsEpoch !== rowsOf.epoch || now.rows > rowsOf.rows.length))
    setTimeout(updateRows, 50);
}

async function updateDeposit() {
  depositAt = Date.now();
  const r = await fetch(api('/api/deposit'));
  if (!r.ok) return;
  const lines = (await r.text()).split('\n').filter((l) => l.length).slice(1);
  const x = [], m = [];
  for (const l of lines) { const v = l.split(',').map(Number); x.push(v[0]); m.push(v[2]); }
  charts.plotDeposit.data.datasets = [series('mass per bed area', x, m, 3)];
  charts.plotDeposit.update('none');
}

// ---- the branch form -------------------------------------------------------------------

async function loadKeys() {
  const r = await fetch(api('/api/keys'));
  if (!r.ok) return;
  keys = await r.json();
  const list = $('keyList');
  list.innerHTML = '';
  for (const k of keys) {
    const o = document.createElement('option');
    o.value = k.path;
    o.label = (k.unit ? '[' + k.unit + '] ' : '') + k.description;
    list.appendChild(o);
  }
}

function addKeyRow(path = '', value = '') {
  const row = document.createElement('div');
  row.className = 'row';
  const key = document.createElement('input');
  key.className = 'key'; key.setAttribute('list', 'keyList'); key.placeholder = 'sediment.model'; key.value = path;
  const val = document.createElement('input');
  val.className = 'value'; val.placeholder = 'value'; val.value = value;
  const hint = document.createElement('span');
  hint.className = 'muted';
  key.addEventListener('change', () => {
    const k = keys.find((x) => x.path === key.value);
    hint.textContent = k ? (k.allowed || k.type) + (k.unit ? ' ' + k.unit : '') : '';
    if (k && !val.value) val.value = k.value;
  });
  const del = document.createElement('button');
  del.textContent = '\u00d7';
  del.onclick = () => row.remove();
  row.append(key, val, del, hint);
  $('branchKeys').appendChild(row);
}

async function makeBranch() {
  const name = $('branchNew').value.trim();
  const out = $('branchMessage');
  if (!name) { show(out, 'give the new branch a name', true); return; }
  let line = 'branch ' + word(name);
  for (const row of $('branchKeys').children) {
    const k = row.querySelector('.key').value.trim();
    let v = row.querySelector('.value').value.trim();
    if (!k) continue;
    const def = keys.find((x) => x.path === k);
    // Strings go without TOML quotes in the form, as in the shell's set.
    if (def && def.value.startsWith('"') && !v.startsWith('"')) v = JSON.stringify(v);
    line += ' ' + word(k + '=' + v);
  }
  if ($('branchFrom').value) line += ' --from ' + word($('branchFrom').value);
  const a = await run(line, out);
  if (a && a.state === 'done' && $('branchSwitch').checked) await run('switch ' + word(name));
}

// ---- wiring ----------------------------------------------------------------------------

function setupControls() {
  $('runButton').onclick = () => run('run until ' + $('runUntil').value);
  $('pauseButton').onclick = () => fetch(api('/api/pause'), { method: 'POST', headers: { 'X-Nigori-Request': '1' } });
  $('stepButton').onclick = () => run('step ' + $('stepCount').value);
  $('checkpointButton').onclick = () => run('checkpoint ' + word($('checkpointName').value.trim())
    .replace(/^''$/, ''));
  $('addKey').onclick = () => addKeyRow();
  $('branchButton').onclick = makeBranch;
  $('diffButton').onclick = () => run('diff ' + word($('diffA').value) + ' ' + word($('diffB').value), $('diffOutput'));
  $('commandForm').onsubmit = (ev) => {
    ev.preventDefault();
    const line = $('commandLine').value;
    $('commandLine').value = '';
    if (line.trim()) command(line).catch((e) => alert(e.message));
  };
  addKeyRow('sediment.model', '');
}

function connect() {
  const es = new EventSource(api('/api/events'));
  es.addEventListener('state', (ev) => {
    $('connection').textContent = 'live';
    $('connection').className = 'up';
    onState(JSON.parse(ev.data));
  });
  es.onerror = () => {
    $('connection').textContent = 'reconnecting';
    $('connection').className = 'down';
  };
}

async function start() {
  setupCharts();
  setupControls();
  setupPanZoom();
  const r = await fetch(api('/api/state'));
  if (r.ok) onState(await r.json());
  else $('connection').textContent = (await r.json().catch(() => ({}))).error || r.statusText;
  connect();
}

start();
