// sdfray explorer: the article's figures as live panels, and a live 3D preview.
//
// Every number drawn here comes from the server (the library's traces, probes,
// field grids and renders); this script only lays out, draws and forwards
// input. Requests are coalesced per panel: at most one is in flight, and the
// latest state is sent when it returns, so dragging never builds a queue.

const SVGNS = 'http://www.w3.org/2000/svg';
const $ = (id) => document.getElementById(id);
const C = {
  ring: '#f0851d', ink: '#1f2933', muted: '#52606d', surface: '#111111', hit: '#2b8a3e',
  'miss-max-distance': '#1c7ed6', 'miss-max-steps': '#c2255c', px: '#e03131', py: '#8a3ffc',
  fixed: '#1864ab', warn: '#e03131',
};

// ---- small helpers ----------------------------------------------------------------------

function el(tag, attrs = {}, parent = null, text = null) {
  const svg = ['svg', 'g', 'path', 'circle', 'line', 'rect', 'text', 'polygon', 'polyline', 'tspan'].includes(tag);
  const e = svg ? document.createElementNS(SVGNS, tag) : document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) if (v !== null && v !== undefined) e.setAttribute(k, v);
  if (text !== null) e.textContent = text;
  if (parent) parent.appendChild(e);
  return e;
}
const clear = (e) => { while (e.firstChild) e.removeChild(e.firstChild); };
const MINUS = '\u2212';
const fix = (v, d = 2) => { const s = (Math.abs(v) < 0.5 * 10 ** -d ? 0 : v).toFixed(d); return s.replace('-', MINUS); };
const sgn = (v, d = 2) => { const s = fix(v, d); return (s.startsWith(MINUS) || Number(s.replace(MINUS, '-')) === 0) ? s : '+' + s; };
const pt = (p, d = 2) => `(${fix(p[0], d)}, ${fix(p[1], d)})`;
const SUB = '₀₁₂₃₄₅₆₇₈₉';
const sub = (n) => String(n).split('').map((c) => SUB[+c]).join('');
const clamp = (v, a, b) => Math.min(b, Math.max(a, v));
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const pretty = (v) => { if (v === 0) return '0'; const d = clamp(3 - Math.floor(Math.log10(Math.abs(v))), 0, 6); return String(+v.toFixed(d)); };

class ApiError extends Error {
  constructor(status, info) { super(info.error || `HTTP ${status}`); this.status = status; this.info = info; }
}

// The server stopped answering (a fetch failed outright): a line at the top of
// the page says so, instead of the drawings going stale without a word; any
// answer, refusals included, takes it away.
function offline(down) {
  const bar = document.getElementById('offline');
  if (bar) bar.hidden = !down;
}

async function api(path, body, method) {
  const init = { method: method || (body === undefined ? 'GET' : 'POST'), headers: {} };
  if (body !== undefined) { init.headers['content-type'] = 'application/json'; init.body = JSON.stringify(body); }
  let res;
  try { res = await fetch(path, init); } catch (e) { offline(true); throw e; }
  offline(false);
  if (!res.ok) {
    let info; try { info = await res.json(); } catch { info = { error: res.statusText }; }
    throw new ApiError(res.status, info);
  }
  const ct = res.headers.get('content-type') || '';
  return ct.includes('json') ? res.json() : res;
}

// Run `fn` with at most one call in flight; calls made meanwhile collapse into one re-run.
function latest(fn) {
  let running = false, again = false;
  const run = () => {
    if (running) { again = true; return; }
    running = true;
    Promise.resolve().then(fn).catch((e) => console.warn(e)).finally(() => {
      running = false;
      if (again) { again = false; run(); }
    });
  };
  return run;
}

// Run `fn` once calls have stopped for `ms`; `.cancel()` drops a pending call
// (text put in an editor from elsewhere must not be overwritten by a late one)
function debounce(fn, ms) {
  let t = 0;
  const d = (...a) => { clearTimeout(t); t = setTimeout(() => fn(...a), ms); };
  d.cancel = () => clearTimeout(t);
  return d;
}

function download(name, blob) {
  const a = el('a', { href: URL.createObjectURL(blob), download: name });
  document.body.appendChild(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 5000);
}

// Download a figure as SVG; a refused request is shown in `box` (where the panel
// has one) instead of failing without a word
async function downloadFigure(name, body, box) {
  try {
    const res = await api('/api/figure', body);
    download(name, await res.blob());
  } catch (e) {
    if (box) showError(box, null, e); else console.warn(e);
  }
}

// ---- a 2D drawing: the plane view, the field background, handles -----------------------

/** What each kind of 2D handle is, for its accessible name. */
const HANDLE_NAMES = { circle: 'circle', radius: "circle's rim", origin: 'ray origin', arrow: 'ray direction', point: 'probed point' };

class Plane {
  constructor(svg, world, sceneOf, cursorEl, legendEl) {
    this.svg = svg; this.world = world; this.sceneOf = sceneOf; this.cursorEl = cursorEl; this.legendEl = legendEl;
    this.gField = el('g', { class: 'world' }, svg);
    this.gOver = el('g', { class: 'over' }, svg);
    this.gHandles = el('g', { class: 'handles' }, svg);
    this.cell = 3; this.drag = null; this.onDrag = null; this.cursor = null; this.fieldOk = false;
    this.layout();
    // (a new field makes the cursor's readout stale too: it is read again)
    this.refreshField = latest(async () => { await this.loadField(); if (this.cursor) this.readCursor(); });
    this.readCursor = latest(() => this.loadCursor());
    svg.addEventListener('pointerdown', (e) => this.down(e));
    svg.addEventListener('pointermove', (e) => this.move(e));
    svg.addEventListener('pointerup', (e) => this.up(e));
    svg.addEventListener('pointercancel', (e) => this.up(e));
    svg.addEventListener('pointerleave', () => { if (!this.drag) { this.cursor = null; this.cursorEl.textContent = '—'; } });
    // the keyboard: every handle takes focus, and the arrow keys move it (10 px a
    // press, 1 px with Shift) as a drag would; the panels redraw their handles, so
    // the one that had focus gets it back
    this.focusKind = null;
    svg.addEventListener('keydown', (e) => this.key(e));
    document.addEventListener('focusin', (e) => {
      const h = e.target.closest && e.target.closest('[data-drag]');
      this.focusKind = h && this.svg.contains(h) ? h.dataset.drag : null;
    });
    new MutationObserver(() => this.decorate()).observe(this.gHandles, { childList: true });
  }

  decorate() {
    for (const h of this.gHandles.querySelectorAll('[data-drag]')) {
      h.setAttribute('tabindex', '0');
      h.setAttribute('role', 'button');
      h.setAttribute('aria-label', `${HANDLE_NAMES[h.dataset.drag] || h.dataset.drag}: arrow keys move it`);
    }
    if (this.focusKind && (document.activeElement === document.body || !document.activeElement)) {
      const h = this.gHandles.querySelector(`[data-drag="${this.focusKind}"]`);
      if (h) h.focus();
    }
  }

  key(e) {
    const h = e.target.closest && e.target.closest('[data-drag]');
    const step = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] }[e.key];
    if (!h || !step || !this.onDrag) return;
    e.preventDefault();
    // the handle's place in the world, moved as a drag from it would move it
    const cx = +h.getAttribute('cx'), cy = +h.getAttribute('cy');
    const at = [this.view.min[0] + cx / this.s, this.view.max[1] - cy / this.s];
    const k = (e.shiftKey ? 1 : 10) / this.s;
    const m = 8 / this.s, v = this.view;
    const to = [clamp(at[0] + step[0] * k, v.min[0] + m, v.max[0] - m), clamp(at[1] + step[1] * k, v.min[1] + m, v.max[1] - m)];
    const d = { kind: h.dataset.drag, start: at, id: 'keyboard' };
    if (this.onDragStart) this.onDragStart(d);
    this.onDrag(d, to);
    if (this.onDragEnd) this.onDragEnd(d);
  }

  layout() {
    const r = this.svg.getBoundingClientRect();
    this.w = Math.max(64, Math.round(r.width)); this.h = Math.max(64, Math.round(r.height));
    const [x0, y0, x1, y1] = this.world;
    const aspect = this.w / this.h, sw = x1 - x0, sh = y1 - y0, cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    const [hw, hh] = sw / sh < aspect ? [sh * aspect / 2, sh / 2] : [sw / 2, sw / aspect / 2];
    this.view = { min: [cx - hw, cy - hh], max: [cx + hw, cy + hh] };
    this.s = this.w / (2 * hw);
    this.svg.setAttribute('viewBox', `0 0 ${this.w} ${this.h}`);
  }

  px(p) { return [(p[0] - this.view.min[0]) * this.s, (this.view.max[1] - p[1]) * this.s]; }
  len(l) { return l * this.s; }
  worldAt(e) {
    const r = this.svg.getBoundingClientRect();
    const x = (e.clientX - r.left) * (this.w / r.width), y = (e.clientY - r.top) * (this.h / r.height);
    return [this.view.min[0] + x / this.s, this.view.max[1] - y / this.s];
  }

  async loadField() {
    const body = { scene: this.sceneOf(), view: this.view, size: [this.w, this.h], cell: this.drag ? 6 : this.cell };
    const f = await api('/api/field', body);
    this.drawField(f);
  }

  drawField(f) {
    const g = this.gField; clear(g);
    const s = this.s;
    g.setAttribute('transform', `matrix(${s} 0 0 ${-s} ${-this.view.min[0] * s} ${this.view.max[1] * s})`);
    const [x0, y0] = this.view.min, [x1, y1] = this.view.max;
    el('rect', { x: x0, y: y0, width: x1 - x0, height: y1 - y0, fill: f.background }, g);
    for (const b of f.bands) el('path', { d: b.d, fill: b.color, 'fill-rule': 'evenodd', class: 'band' }, g);
    if (f.iso) el('path', { d: f.iso, fill: 'none', stroke: '#33415c', 'stroke-opacity': 0.22, 'stroke-width': 0.8, class: 'iso' }, g);
    if (f.surface) el('path', { d: f.surface, fill: 'none', stroke: C.surface, 'stroke-width': 2, 'stroke-linejoin': 'round', class: 'surface' }, g);
    this.fieldOk = true;
    if (this.legendEl) drawLegend(this.legendEl, f);
  }

  async loadCursor() {
    const at = this.cursor;
    if (!at) return;
    const r = await api('/api/value', { scene: this.sceneOf(), points: [at] });
    // (the value of the point it was read at, whatever the cursor did meanwhile)
    if (this.cursor) this.cursorEl.textContent = `d${pt(at)} = ${sgn(r.values[0], 3)}`;
  }

  down(e) {
    const h = e.target.closest('[data-drag]');
    if (!h) return;
    e.preventDefault();
    this.svg.setPointerCapture(e.pointerId);
    this.drag = { kind: h.dataset.drag, start: this.worldAt(e), id: e.pointerId };
    if (this.onDragStart) this.onDragStart(this.drag);
    this.svg.classList.add('dragging');
  }

  move(e) {
    const p = this.worldAt(e);
    this.cursor = p; this.readCursor();
    // a handle stays inside the figure, 8 px from its edge, where it can be grabbed again
    const m = 8 / this.s, v = this.view;
    const q = [clamp(p[0], v.min[0] + m, v.max[0] - m), clamp(p[1], v.min[1] + m, v.max[1] - m)];
    if (this.drag && this.onDrag) this.onDrag(this.drag, q);
  }

  up(e) {
    if (!this.drag) return;
    const d = this.drag; this.drag = null;
    try { this.svg.releasePointerCapture(e.pointerId); } catch { /* already released */ }
    this.svg.classList.remove('dragging');
    if (this.onDragEnd) this.onDragEnd(d);
  }
}

// The colour legend: the bar from the deepest inside value to the farthest outside one, 0 marked.
function drawLegend(host, f) {
  clear(host);
  el('span', { class: 'title' }, host, 'SDF value');
  const lo = Math.min(f.lo, 0), hi = Math.max(f.hi, 0);
  // the inside part takes a fixed 35% of the bar so its labels never collide (as the figures' legend)
  const split = lo < 0 && hi > 0 ? 0.35 : lo < 0 ? 1 : 0;
  const x = (v) => (v < 0 ? (v - lo) / -lo * split : split + v / Math.max(hi, 1e-6) * (1 - split));
  const scale = el('div', { class: 'scale' }, host);
  const at = (cls, v, text) => { const e = el('span', { class: cls }, scale, text); e.style.left = `${x(v) * 100}%`; return e; };
  if (lo < 0) at('word', lo / 2, 'inside');
  if (hi > 0) at('word', hi / 2, 'outside');
  const bar = el('div', { class: 'bar' }, scale);
  for (const piece of f.legend) {
    const s = el('span', {}, bar);
    s.style.width = `${(x(piece.to) - x(piece.from)) * 100}%`;
    s.style.background = piece.color;
  }
  const z = el('i', { class: 'zero' }, bar);
  z.style.left = `calc(${x(0) * 100}% - 1px)`;
  if (lo < 0) at('num start', lo, sgn(lo, 2));
  at(`num zero-label${split === 0 ? ' start' : split === 1 ? ' end' : ''}`, 0, '0 surface');
  if (hi > 0) at('num end', hi, sgn(hi, 2));
  el('span', { class: 'info' }, host, `iso-lines every ${pretty(f.step)}${f.lipschitz !== 1 ? ` · Lipschitz bound L = ${pretty(f.lipschitz)}` : ''}`);
}

// Arrow (pixel coordinates) with a filled head.
function arrow(g, a, b, color, width, cls, attrs = {}) {
  const dx = b[0] - a[0], dy = b[1] - a[1], L = Math.hypot(dx, dy) || 1, ux = dx / L, uy = dy / L;
  const head = 6 + 2.5 * width, bx = b[0] - ux * head, by = b[1] - uy * head, nx = -uy, ny = ux;
  const grp = el('g', { class: cls, ...attrs }, g);
  el('line', { x1: a[0], y1: a[1], x2: bx + ux, y2: by + uy, stroke: color, 'stroke-width': width, 'stroke-linecap': 'round' }, grp);
  el('path', { d: `M${b[0]} ${b[1]}L${bx + nx * head * 0.42} ${by + ny * head * 0.42}L${bx - nx * head * 0.42} ${by - ny * head * 0.42}Z`, fill: color }, grp);
  return grp;
}

function label(g, p, text, color = C.ink, anchor = 'middle', size = 11.5) {
  return el('text', { x: p[0], y: p[1], fill: color, 'text-anchor': anchor, 'font-size': size }, g, text);
}

function endMarker(g, plane, t, color) {
  const e = plane.px(t.end);
  if (t.outcome === 'hit') {
    el('circle', { class: 'end hit', cx: e[0], cy: e[1], r: 5, fill: C.hit, stroke: '#fff', 'stroke-width': 1.5 }, g);
  } else if (t.outcome === 'miss-max-distance') {
    const o = plane.px(t.origin), L = Math.hypot(e[0] - o[0], e[1] - o[1]) || 1;
    const u = [(e[0] - o[0]) / L, (e[1] - o[1]) / L];
    arrow(g, [e[0] - u[0] * 12, e[1] - u[1] * 12], [e[0] + u[0] * 3, e[1] + u[1] * 3], color, 1.8, 'end miss-max-distance');
  } else {
    const k = 4.5;
    el('path', { class: 'end miss-max-steps', d: `M${e[0] - k} ${e[1] - k}L${e[0] + k} ${e[1] + k}M${e[0] - k} ${e[1] + k}L${e[0] + k} ${e[1] - k}`, stroke: C['miss-max-steps'], 'stroke-width': 2.4, 'stroke-linecap': 'round' }, g);
  }
}

function showError(box, editor, err) {
  clear(box);
  const info = err.info || {};
  if (info.line > 0) {
    // (an error in an imported file names it: its line is not the editor's)
    el('b', {}, box, info.imported ? `${info.file}:${info.line}:${info.col}: ` : `line ${info.line}, col ${info.col}: `);
    box.appendChild(document.createTextNode(info.message || err.message));
    if (info.source_line) {
      // (in a block of its own that never wraps, so the caret stays under its
      // column; a long line is shown around the column, as the CLI does)
      const chars = Array.from(info.source_line), at = Math.max(0, info.col - 1), half = 36;
      const from = chars.length > 2 * half && at > half ? at - half : 0;
      const to = Math.min(chars.length, from + 2 * half);
      const head = from > 0 ? '…' : '', tail = to < chars.length ? '…' : '';
      const shown = head + chars.slice(from, to).join('') + tail;
      el('pre', { class: 'source' }, box, `${shown}\n${' '.repeat(head.length + at - from)}^`);
    }
  } else {
    box.appendChild(document.createTextNode(info.error || err.message));
  }
  // the calls that led there, innermost first
  (info.trail || []).forEach((step, i) => {
    box.appendChild(document.createTextNode(`${i === 0 && info.source_line ? '' : '\n'}= ${step}`));
  });
  box.hidden = false;
  if (editor) editor.markError((info.imported ? info.script_line : info.line) || 0);
}

function hideError(box, editor) {
  box.hidden = true; clear(box);
  if (editor) editor.markError(0);
}

// ---- a code editor: a textarea with a line-number gutter ---------------------------------

function makeEditor(host, { onInput, onSave }) {
  const gutter = el('pre', { class: 'gutter', 'aria-hidden': 'true' }, host);
  const ta = el('textarea', { spellcheck: 'false', autocapitalize: 'off', autocomplete: 'off', wrap: 'off', 'aria-label': 'scene script', title: 'Tab indents; Esc, then Tab, moves to the next control' }, host);
  // `bad`: the line an error points at; `warned`: the lines warnings point at;
  // `leaving`: Esc was pressed, so the next Tab moves focus on instead of
  // indenting (the keyboard is never trapped here)
  let bad = 0, warned = new Set(), leaving = false;
  // (the gutter is rebuilt only when what it shows changes: the line count or a
  // mark; at 10 000 lines a rebuild on every keystroke took half of its time)
  let shown = '';
  const renumber = () => {
    let n = 1;
    for (let i = ta.value.indexOf('\n'); i >= 0; i = ta.value.indexOf('\n', i + 1)) n++;
    const key = `${n} ${bad} ${[...warned].join(',')}`;
    if (key === shown) { gutter.scrollTop = ta.scrollTop; return; }
    shown = key;
    clear(gutter);
    for (let i = 1; i <= n; i++) {
      if (i === bad) el('span', { class: 'bad' }, gutter, String(i));
      else if (warned.has(i)) el('span', { class: 'warned' }, gutter, String(i));
      else gutter.appendChild(document.createTextNode(String(i)));
      if (i < n) gutter.appendChild(document.createTextNode('\n'));
    }
    gutter.scrollTop = ta.scrollTop;
  };
  ta.addEventListener('input', () => { renumber(); onInput(ta.value); });
  ta.addEventListener('scroll', () => { gutter.scrollTop = ta.scrollTop; });
  ta.addEventListener('focus', () => { leaving = false; });
  ta.addEventListener('keydown', (e) => {
    if (e.key === 'Escape') { leaving = true; return; }
    if (e.key === 'Tab' && leaving) { leaving = false; return; }
    leaving = false;
    if (e.key === 'Tab' && !e.shiftKey) {
      e.preventDefault();
      const { selectionStart: a, selectionEnd: b } = ta;
      if (ta.value.slice(a, b).includes('\n')) {
        // a selection of lines: each is indented, and stays selected
        const start = ta.value.lastIndexOf('\n', a - 1) + 1;
        const end = ta.value[b - 1] === '\n' ? b - 1 : b;
        const lines = ta.value.slice(start, end).split('\n');
        ta.setRangeText(lines.map((l) => '    ' + l).join('\n'), start, end, 'select');
      } else {
        ta.setRangeText('    ', a, b, 'end');
      }
      renumber(); onInput(ta.value);
    } else if ((e.ctrlKey || e.metaKey) && e.key === 's') {
      e.preventDefault();
      if (onSave) onSave();
    }
  });
  renumber();
  return {
    textarea: ta,
    get value() { return ta.value; },
    set value(v) { ta.value = v; renumber(); },
    // another script altogether (a scene picked): shown from its start, not
    // scrolled as the last one was
    load(v) { ta.value = v; ta.scrollLeft = 0; ta.scrollTop = 0; renumber(); },
    markError(line) { bad = line; renumber(); },
    markWarnings(lines) { warned = new Set(lines.filter((l) => l > 0)); renumber(); },
  };
}

// ---- panel 1: distance-guided stepping -----------------------------------------------------

const STEP_DEFAULT = { circle: { c: [0.8, 0], r: 0.9 }, origin: [-1.4, -0.47], angle: 34, method: 'sphere', fixed: 0.25, eps: 1e-3, maxSteps: 64, maxDist: 6, stepMode: false, k: 0 };

function steppingPanel() {
  let rimAt = null; // which compass point of the circle the rim handle is at
  const S = { ...structuredClone(STEP_DEFAULT), trace: null };
  const scene = () => ({ circles: [{ center: S.circle.c, radius: S.circle.r }] });
  const plane = new Plane($('step-svg'), [-2.2, -1.3, 2.2, 1.3], scene, $('step-cursor'), $('step-legend'));
  const dir = () => [Math.cos(S.angle * Math.PI / 180), Math.sin(S.angle * Math.PI / 180)];

  const request = latest(async () => {
    const march = { method: S.method, epsilon: S.eps, max_steps: S.maxSteps, max_distance: S.maxDist };
    if (S.method === 'fixed') march.step = S.fixed;
    S.trace = await api('/api/trace', { scene: scene(), origin: S.origin, angle: S.angle, march });
    S.k = clamp(S.k, 0, S.trace.traces[0].steps - 1);
    draw();
  });

  function draw() {
    const g = plane.gOver; clear(g);
    const hg = plane.gHandles; clear(hg);
    const R = S.trace;
    if (R) {
      const t = R.traces[0];
      const n = t.samples.length;
      const show = S.stepMode ? [S.k] : [...Array(n).keys()];
      const last = S.stepMode ? S.k : n - 1;
      const rings = el('g', { class: 'rings' }, g);
      const fixed = S.method === 'fixed';
      for (const i of show) {
        const s = t.samples[i], c = plane.px(s.p), rr = plane.len(s.r);
        // fixed steps ignore the rings: draw them faint, to show where a step overshoots one
        const fill = fixed ? 0 : S.stepMode ? 0.14 : 0.09;
        if (rr >= 0.5) el('circle', { class: 'ring', cx: c[0], cy: c[1], r: rr, fill: C.ring, 'fill-opacity': fill, stroke: C.ring, 'stroke-opacity': fixed ? 0.45 : 1, 'stroke-width': S.stepMode ? 2.2 : 1.6 }, rings);
        if (s.touch && rr >= 2) {
          const q = plane.px(s.touch);
          el('line', { class: 'radius', x1: c[0], y1: c[1], x2: q[0], y2: q[1], stroke: C.ring, 'stroke-width': 1, 'stroke-dasharray': '3 2' }, rings);
          el('circle', { class: 'touch', cx: q[0], cy: q[1], r: 2.4, fill: '#fff', stroke: C.ring, 'stroke-width': 1.4 }, rings);
        }
      }
      // the ray: the whole path, or up to the current sample in step mode
      const o = plane.px(t.origin);
      const stop = S.stepMode ? plane.px(t.samples[Math.min(S.k + 1, n - 1)].p) : plane.px(t.end);
      const rayG = el('g', { class: `ray ${t.outcome}`, 'data-steps': t.steps }, g);
      if (S.stepMode) {
        const full = plane.px(t.end);
        el('line', { x1: o[0], y1: o[1], x2: full[0], y2: full[1], stroke: C.ink, 'stroke-opacity': 0.18, 'stroke-width': 1.5, 'stroke-dasharray': '4 4' }, rayG);
      }
      el('line', { class: 'path', x1: o[0], y1: o[1], x2: stop[0], y2: stop[1], stroke: fixed ? C.fixed : C.ink, 'stroke-width': 1.8, 'stroke-linecap': 'round' }, rayG);
      if (S.stepMode && S.k + 1 < n) {
        const a = plane.px(t.samples[S.k].p), b = plane.px(t.samples[S.k + 1].p);
        if (Math.hypot(b[0] - a[0], b[1] - a[1]) > 10) arrow(rayG, a, b, C.ring, 2.6, 'step-arrow');
      }
      const side = (() => { const d = [t.dir[0], -t.dir[1]], nrm = [-d[1], d[0]]; return nrm[1] > 0 ? [-nrm[0], -nrm[1]] : nrm; })();
      let lastLabel = null;
      for (let i = 0; i <= last; i++) {
        const c = plane.px(t.samples[i].p);
        if (fixed) el('rect', { class: 'sample', x: c[0] - 2.8, y: c[1] - 2.8, width: 5.6, height: 5.6, fill: C.fixed, stroke: '#fff', 'stroke-width': 0.8 }, rayG);
        else el('circle', { class: 'sample', cx: c[0], cy: c[1], r: i === S.k && S.stepMode ? 4 : 2.8, fill: C.ink, stroke: '#fff', 'stroke-width': 0.8 }, rayG);
        if ((S.stepMode && i === S.k) || (!S.stepMode && (!lastLabel || Math.hypot(c[0] - lastLabel[0], c[1] - lastLabel[1]) > 24))) {
          label(rayG, [c[0] + side[0] * 13, c[1] + side[1] * 13 + 4], 'p' + sub(i));
          lastLabel = c;
        }
      }
      if (!S.stepMode) endMarker(rayG, plane, t, fixed ? C.fixed : C.ink);
      for (const p of t.skipped) {
        const c = plane.px(p);
        el('circle', { class: 'skipped', cx: c[0], cy: c[1], r: 6, fill: 'none', stroke: C.warn, 'stroke-width': 2 }, g);
        label(g, [c[0], c[1] - 11], 'stepped over', C.warn, 'middle', 11);
      }
      if (t.ended_inside && !S.stepMode) {
        const c = plane.px(t.samples[n - 1].p);
        label(g, [c[0], c[1] + 20], `landed inside: d = ${sgn(t.samples[n - 1].d, 2)}`, C.warn, 'middle', 11);
      }
      readout(R, t);
    }
    // handles: the circle (move), its rim (resize), the origin, the arrow
    const cc = plane.px(S.circle.c), cr = plane.len(S.circle.r);
    el('circle', { class: 'drag-body', 'data-drag': 'circle', cx: cc[0], cy: cc[1], r: cr, fill: 'transparent' }, hg);
    el('circle', { cx: cc[0], cy: cc[1], r: 3, fill: C.muted, 'pointer-events': 'none' }, hg);
    // (the rim handle sits up and to the right, or, where that is off the figure,
    // at the first of the other seven compass points that is on it)
    const onFigure = (q) => q[0] >= 8 && q[0] <= plane.w - 8 && q[1] >= 8 && q[1] <= plane.h - 8;
    const rims = [45, 0, 90, -45, 135, -90, 180, -135].map((deg) => {
      const a = deg * Math.PI / 180;
      return [cc[0] + cr * Math.cos(a), cc[1] - cr * Math.sin(a)];
    });
    // (kept while the rim is dragged, so that it stays under the pointer)
    const dragging = plane.drag && plane.drag.kind === 'radius';
    if (!dragging || rimAt === null) rimAt = Math.max(0, rims.findIndex(onFigure));
    const rim = rims[rimAt];
    el('circle', { class: 'handle', 'data-drag': 'radius', cx: rim[0], cy: rim[1], r: 6, fill: '#fff', stroke: C.ink, 'stroke-width': 1.5 }, hg);
    const o = plane.px(S.origin), d = dir(), tip = [o[0] + d[0] * 56, o[1] - d[1] * 56];
    arrow(hg, o, tip, C.ink, 2.6, 'direction');
    el('circle', { class: 'handle', 'data-drag': 'arrow', id: 'step-arrow-handle', cx: tip[0], cy: tip[1], r: 11, fill: 'transparent', stroke: C.ring, 'stroke-opacity': 0.0 }, hg);
    el('circle', { class: 'handle origin', 'data-drag': 'origin', id: 'step-origin-handle', cx: o[0], cy: o[1], r: 6.5, fill: C.ink, stroke: '#fff', 'stroke-width': 1.6 }, hg);
    $('step-svg').dataset.circle = `${S.circle.c[0].toFixed(3)},${S.circle.c[1].toFixed(3)},${S.circle.r.toFixed(3)}`;
  }

  function readout(R, t) {
    const box = $('step-count'); clear(box);
    const what = { hit: 'Hit', 'miss-max-distance': 'Missed (max distance)', 'miss-max-steps': 'Missed (out of steps)' }[t.outcome];
    el('span', { class: `o-${t.outcome}` }, box, what);
    box.appendChild(document.createTextNode(` after ${t.steps} step${t.steps === 1 ? '' : 's'}`));
    // (a ray that starts inside a shape stops at its first sample; a fixed step
    // "hits" where it lands inside, past the surface)
    const last = t.samples.at(-1);
    if (t.samples.length && t.samples[0].d < 0) box.appendChild(document.createTextNode(': it starts inside the shape'));
    else if (t.outcome === 'hit' && last && last.d < -R.epsilon) box.appendChild(document.createTextNode(`, but it landed inside the shape (d = ${sgn(last.d, 2)}): the step overshot the surface`));
    box.dataset.steps = t.steps; box.dataset.outcome = t.outcome;
    const n = t.samples.length;
    $('step-prev').disabled = !S.stepMode || S.k <= 0;
    $('step-next').disabled = !S.stepMode || S.k >= n - 1;
    // (each step evaluates the field once: sample p₀ is step 1's, as the count above says)
    $('step-index').textContent = S.stepMode ? `step ${S.k + 1} of ${n}: p${sub(S.k)}` : `${n} sample${n === 1 ? '' : 's'}`;
    const m = $('step-math'); clear(m);
    if (!S.stepMode) {
      const L = R.lipschitz !== 1 ? `/L (L = ${pretty(R.lipschitz)})` : '';
      m.appendChild(document.createTextNode(S.method === 'fixed'
        ? `fixed: pₙ₊₁ = pₙ + s·r̂, s = ${pretty(S.fixed)}\nthe field is only checked, never trusted`
        : `pₙ₊₁ = pₙ + d(pₙ)${L}·r̂\nr̂ = ${pt(t.dir, 3)}\nturn on "Step by step" to follow each step`));
      return;
    }
    const k = S.k, s = t.samples[k], L = R.lipschitz;
    const line = (txt, v) => { m.appendChild(document.createTextNode(txt)); if (v !== undefined) el('span', { class: 'v' }, m, v); };
    line(`p${sub(k)} = `, pt(s.p, 3)); line(`\nt${sub(k)} = ${fix(s.t, 3)}\n`);
    line(`d(p${sub(k)}) = `, sgn(s.d, 4));
    if (k === n - 1) {
      // (a sample below −ε is inside the shape: the march stopped there, off its surface)
      if (t.outcome === 'hit' && s.d < -R.epsilon) line(` < ε = ${pretty(R.epsilon)}\n→ hit, but inside the shape: the ray stops there, off the surface`);
      else if (t.outcome === 'hit') line(` < ε = ${pretty(R.epsilon)}\n→ hit: the ray stops on the surface`);
      else if (t.outcome === 'miss-max-distance') line(`\nt + step = ${fix(s.t + s.step, 3)}\n  > max distance ${pretty(R.max_distance)}\n→ miss: the ray left the range`);
      else line(`\n${n} sample${n === 1 ? '' : 's'} = max steps ${R.max_steps}\n→ miss: out of steps`);
      return;
    }
    const next = t.samples[k + 1];
    const stepWord = S.method === 'fixed' ? 's' : L !== 1 ? `d(p${sub(k)})/L` : `d(p${sub(k)})`;
    line(` ≥ ε = ${pretty(R.epsilon)}\n`);
    line(`p${sub(k + 1)} = p${sub(k)} + ${stepWord}·r̂\n   = ${pt(s.p, 3)}\n     + `, fix(s.step, 3));
    line(`·${pt(t.dir, 3)}\n   = `, pt(next.p, 3));
  }

  plane.onDragStart = (d) => {
    d.circle = structuredClone(S.circle); d.origin = [...S.origin];
  };
  plane.onDrag = (d, p) => {
    if (d.kind === 'circle') {
      S.circle.c = [d.circle.c[0] + p[0] - d.start[0], d.circle.c[1] + p[1] - d.start[1]];
      plane.refreshField();
    } else if (d.kind === 'radius') {
      S.circle.r = clamp(Math.hypot(p[0] - S.circle.c[0], p[1] - S.circle.c[1]), 0.05, 3);
      plane.refreshField();
    } else if (d.kind === 'origin') {
      S.origin = [d.origin[0] + p[0] - d.start[0], d.origin[1] + p[1] - d.start[1]];
    } else if (d.kind === 'arrow') {
      S.angle = Math.atan2(p[1] - S.origin[1], p[0] - S.origin[0]) * 180 / Math.PI;
    }
    draw(); request();
  };
  plane.onDragEnd = (d) => { if (d.kind === 'circle' || d.kind === 'radius') plane.refreshField(); };

  const outs = () => {
    $('step-eps-out').textContent = pretty(S.eps); $('step-eps').setAttribute('aria-valuetext', `ε = ${pretty(S.eps)}`);
    $('step-max-steps-out').textContent = S.maxSteps;
    $('step-max-dist-out').textContent = pretty(S.maxDist);
    $('step-fixed-out').textContent = pretty(S.fixed);
    $('step-fixed-row').hidden = S.method !== 'fixed';
    for (const b of $('step-method').children) b.classList.toggle('on', b.dataset.value === S.method);
    $('step-mode').checked = S.stepMode;
  };
  const sync = () => {
    $('step-eps').value = Math.log10(S.eps); $('step-max-steps').value = S.maxSteps;
    $('step-max-dist').value = S.maxDist; $('step-fixed').value = S.fixed; outs();
  };
  $('step-eps').addEventListener('input', (e) => { S.eps = +(10 ** e.target.value).toPrecision(2); outs(); request(); });
  $('step-max-steps').addEventListener('input', (e) => { S.maxSteps = +e.target.value; outs(); request(); });
  $('step-max-dist').addEventListener('input', (e) => { S.maxDist = +e.target.value; outs(); request(); });
  $('step-fixed').addEventListener('input', (e) => { S.fixed = +e.target.value; outs(); request(); });
  $('step-method').addEventListener('click', (e) => {
    const v = e.target.dataset.value; if (!v) return;
    S.method = v; outs(); request();
  });
  $('step-mode').addEventListener('change', (e) => { S.stepMode = e.target.checked; S.k = 0; outs(); draw(); });
  $('step-prev').addEventListener('click', () => { S.k = Math.max(0, S.k - 1); draw(); });
  $('step-next').addEventListener('click', () => { if (S.trace) S.k = Math.min(S.trace.traces[0].steps - 1, S.k + 1); draw(); });
  $('step-reset').addEventListener('click', () => {
    Object.assign(S, structuredClone(STEP_DEFAULT)); sync(); plane.refreshField(); request();
  });
  $('step-svg-dl').addEventListener('click', async () => {
    const fixed = S.method === 'fixed';
    const body = {
      kind: fixed ? 'fixed-vs-sphere' : 'stepping', scene: scene(), origin: S.origin, dir: dir(),
      march: { epsilon: S.eps, max_steps: S.maxSteps, max_distance: S.maxDist, ...(fixed ? { step: S.fixed } : {}) },
      view: { min: [-2.2, -1.3], max: [2.2, 1.3] },
    };
    await downloadFigure(fixed ? 'fixed-vs-sphere.svg' : 'stepping.svg', body, null);
  });
  sync();
  return {
    show() { plane.layout(); plane.refreshField(); request(); draw(); },
    resize() { plane.layout(); plane.refreshField(); draw(); },
  };
}

// ---- panel 2: a fan of rays through a scene --------------------------------------------------

const SCENE_DEFAULT = { origin: [-2.4, 0.2], angle: -5, rays: 9, spread: 60, maxSteps: 64, maxDist: 6.5 };

const SCENE_WORLD = [-2.6, -1.3, 2.6, 1.8];

function scenePanel(starter) {
  let served = null;
  const S = { ...structuredClone(SCENE_DEFAULT), script: starter, good: starter, trace: null };
  const plane = new Plane($('scene-svg'), SCENE_WORLD, () => ({ script: S.good }), $('scene-cursor'), $('scene-legend'));
  // the script's own `figure(..).view(..)` (the panel's view without one); a ray
  // origin the new view leaves out moves in, where it can be grabbed
  function adoptView(v) {
    const world = v ? [v.min[0], v.min[1], v.max[0], v.max[1]] : SCENE_WORLD;
    if (world.every((x, i) => x === plane.world[i])) return;
    plane.world = world; plane.layout();
    originInView();
  }
  function originInView() {
    const { min, max } = plane.view, o = S.origin;
    if (!(o[0] > min[0] && o[0] < max[0] && o[1] > min[1] && o[1] < max[1])) {
      S.origin = [min[0] + 0.08 * (max[0] - min[0]), (min[1] + max[1]) / 2];
    }
  }
  const dir = () => [Math.cos(S.angle * Math.PI / 180), Math.sin(S.angle * Math.PI / 180)];

  const request = latest(async () => {
    const march = { epsilon: 1e-3, max_steps: S.maxSteps, max_distance: S.maxDist };
    const script = S.good;
    const trace = await api('/api/trace', { scene: { script }, origin: S.origin, angle: S.angle, rays: S.rays, spread: S.spread, march });
    // a newer good script came back meanwhile (the served file, loaded at start):
    // this answer is of the old scene, and must not draw over the new one
    if (S.good !== script) { request(); return; }
    S.trace = trace;
    draw();
  });

  // a new script: check it with a trace first; only a good one replaces the drawing
  const tryScript = latest(async () => {
    const script = S.script;
    const march = { epsilon: 1e-3, max_steps: S.maxSteps, max_distance: S.maxDist };
    const inputs = () => JSON.stringify([S.origin, S.angle, S.rays, S.spread, S.maxSteps, S.maxDist]);
    const asked = inputs();
    try {
      const r = await api('/api/trace', { scene: { script }, origin: S.origin, angle: S.angle, rays: S.rays, spread: S.spread, march });
      S.good = script;
      // (a slider or the origin moved while the script was checked: this trace is
      // of the old values, and the latest input wins)
      const current = inputs() === asked;
      if (current) S.trace = r;
      hideError($('scene-error'), editor);
      const o = S.origin;
      adoptView(r.view);
      plane.refreshField(); draw();
      // (the origin moved into the new view: trace from there)
      if (S.origin !== o || !current) request();
    } catch (e) {
      if (e.status >= 400 && e.status < 500) showError($('scene-error'), editor, e); else throw e;
    }
  });
  const onInput = debounce((v) => { S.script = v; tryScript(); if (served) served.changed(); }, 250);
  const editor = makeEditor($('scene-editor'), { onInput, onSave: () => served && served.save() });
  editor.value = starter;

  function draw() {
    const g = plane.gOver; clear(g);
    const hg = plane.gHandles; clear(hg);
    const R = S.trace;
    if (R) {
      const ringsG = el('g', { class: 'rings' }, g);
      const seen = [];
      for (const t of R.traces) {
        const col = C[t.outcome];
        for (const s of t.samples) {
          const c = plane.px(s.p), r = plane.len(s.r);
          if (r < 0.5 || seen.some((q) => Math.hypot(q[0] - c[0], q[1] - c[1]) < 0.5 && Math.abs(q[2] - r) < 0.5)) continue;
          seen.push([c[0], c[1], r]);
          el('circle', { class: 'ring', cx: c[0], cy: c[1], r, fill: 'none', stroke: C.ring, 'stroke-opacity': 0.55, 'stroke-width': 1.1 }, ringsG);
          if (s.touch && r > 2) {
            const q = plane.px(s.touch);
            el('circle', { class: 'touch', cx: q[0], cy: q[1], r: 1.8, fill: '#fff', stroke: col, 'stroke-width': 1.1 }, ringsG);
          }
        }
      }
      for (const t of R.traces) {
        const col = C[t.outcome];
        const rg = el('g', { class: `ray ${t.outcome}`, 'data-outcome': t.outcome, 'data-steps': t.steps }, g);
        const o = plane.px(t.origin), e = plane.px(t.end);
        el('line', { class: 'path', x1: o[0], y1: o[1], x2: e[0], y2: e[1], stroke: col, 'stroke-width': 1.8, 'stroke-linecap': 'round' }, rg);
        for (const s of t.samples) {
          const c = plane.px(s.p);
          el('circle', { class: 'sample', cx: c[0], cy: c[1], r: 2.2, fill: col, stroke: '#fff', 'stroke-width': 0.6 }, rg);
        }
        endMarker(rg, plane, t, col);
      }
      $('scene-n-hit').textContent = R.counts.hit;
      $('scene-n-dist').textContent = R.counts['miss-max-distance'];
      $('scene-n-steps').textContent = R.counts['miss-max-steps'];
      const steps = R.traces.reduce((a, t) => a + t.steps, 0);
      const box = $('scene-summary');
      box.textContent = `${R.traces.length} ray${R.traces.length === 1 ? '' : 's'} · ${steps} step${steps === 1 ? '' : 's'} · ${fix(steps / R.traces.length, 1)} per ray`;
      box.dataset.rays = R.traces.length;
    }
    const o = plane.px(S.origin), d = dir(), tip = [o[0] + d[0] * 56, o[1] - d[1] * 56];
    arrow(hg, o, tip, C.ink, 2.6, 'direction');
    el('circle', { class: 'handle', 'data-drag': 'arrow', id: 'scene-arrow-handle', cx: tip[0], cy: tip[1], r: 11, fill: 'transparent' }, hg);
    el('circle', { class: 'handle origin', 'data-drag': 'origin', id: 'scene-origin-handle', cx: o[0], cy: o[1], r: 6.5, fill: C.ink, stroke: '#fff', 'stroke-width': 1.6 }, hg);
  }

  plane.onDragStart = (d) => { d.origin = [...S.origin]; };
  plane.onDrag = (d, p) => {
    if (d.kind === 'origin') S.origin = [d.origin[0] + p[0] - d.start[0], d.origin[1] + p[1] - d.start[1]];
    else if (d.kind === 'arrow') S.angle = Math.atan2(p[1] - S.origin[1], p[0] - S.origin[0]) * 180 / Math.PI;
    draw(); request();
  };

  const outs = () => {
    $('scene-rays-out').textContent = S.rays; $('scene-spread-out').textContent = `${S.spread}°`;
    $('scene-max-steps-out').textContent = S.maxSteps; $('scene-max-dist-out').textContent = pretty(S.maxDist);
  };
  const sync = () => {
    $('scene-rays').value = S.rays; $('scene-spread').value = S.spread;
    $('scene-max-steps').value = S.maxSteps; $('scene-max-dist').value = S.maxDist; outs();
  };
  for (const [id, key] of [['scene-rays', 'rays'], ['scene-spread', 'spread'], ['scene-max-steps', 'maxSteps'], ['scene-max-dist', 'maxDist']]) {
    $(id).addEventListener('input', (e) => { S[key] = +e.target.value; outs(); request(); });
  }
  $('scene-reset').addEventListener('click', () => {
    Object.assign(S, structuredClone(SCENE_DEFAULT)); originInView(); sync(); request();
  });
  $('scene-svg-dl').addEventListener('click', async () => {
    const body = {
      kind: 'scene', scene: { script: S.good }, origin: S.origin, dir: dir(), rays: S.rays, spread: S.spread,
      march: { max_steps: S.maxSteps, max_distance: S.maxDist }, view: { min: plane.view.min, max: plane.view.max },
    };
    await downloadFigure('scene.svg', body, $('scene-error'));
  });
  sync();
  return {
    editor,
    attach(f) { served = f; },
    setScript(text) { onInput.cancel(); editor.value = text; S.script = text; tryScript(); },
    // (an imported file changed: the same script traces, and bounds, anew)
    refresh() { tryScript(); },
    get script() { return editor.value; },
    show() { plane.layout(); plane.refreshField(); request(); draw(); },
    resize() { plane.layout(); plane.refreshField(); draw(); },
  };
}

// ---- panel 3: gradient probes and the normal ---------------------------------------------------

// (each view leaves room past the shape for the probes and the normal's arrow
// and label, wherever on the surface the point is dragged)
const SHAPES = {
  'unit-circle': { scene: { builtin: 'unit-circle' }, view: [-2.6, -1.7, 2.6, 1.7], point: [0.643, 0.766] },
  'rounded-box': { scene: { boxes: [{ center: [0, 0], half: [1.2, 0.7], round: 0.3 }] }, view: [-2.6, -1.5, 2.6, 1.5], point: [0.6, 0.7] },
  box: { scene: { boxes: [{ center: [0, 0], half: [1.2, 0.7] }] }, view: [-2.6, -1.5, 2.6, 1.5], point: [1.15, 0.7] },
  'circles-and-ground': { scene: { builtin: 'circles-and-ground' }, view: [-3.0, -1.3, 3.4, 2.3], point: [0.3, 0.25] },
  'squashed-ellipse': { scene: { builtin: 'squashed-ellipse' }, view: [-2.6, -1.7, 3.0, 1.3], point: [1.0, 0.3] },
};

function normalPanel() {
  const S = { shape: 'unit-circle', eps: 0.12, point: SHAPES['unit-circle'].point, probe: null };
  const plane = new Plane($('normal-svg'), SHAPES[S.shape].view, () => SHAPES[S.shape].scene, $('normal-cursor'), $('normal-legend'));
  // `want`: the point asked for (a drag's, a shape's default); once answered it
  // becomes the snapped point, unless a newer one was asked for meanwhile (a new
  // ε must not send the old shape's point while the new shape's is in flight)
  let want = S.point;
  const request = latest(async () => {
    const asked = want;
    const r = await api('/api/probe', { scene: SHAPES[S.shape].scene, point: asked, eps: S.eps, snap: true });
    S.probe = r; S.point = r.point;
    if (want === asked) want = r.point;
    draw();
  });

  function draw() {
    const g = plane.gOver; clear(g); const hg = plane.gHandles; clear(hg);
    const P = S.probe;
    if (!P) return;
    const p = plane.px(P.point);
    // where the gradient vanishes (a circle's centre) there is no normal to draw:
    // the probes, their values and the readout say so
    if (!P.normal) {
      for (const [s, col, which] of [[P.left, C.px, 'left'], [P.right, C.px, 'right'], [P.below, C.py, 'below'], [P.above, C.py, 'above']]) {
        const c = plane.px(s.p);
        el('circle', { class: `probe ${which}`, cx: c[0], cy: c[1], r: 5, fill: col, stroke: '#fff', 'stroke-width': 1.5 }, g);
      }
      label(g, [p[0], p[1] - 16], `all four probes read ${sgn(P.left.d, 3)}: ∇d = 0, no normal here`, C.muted, 'middle', 11.5);
      el('circle', { class: 'handle point', 'data-drag': 'point', id: 'normal-point-handle', cx: p[0], cy: p[1], r: 7, fill: '#000', stroke: '#fff', 'stroke-width': 1.8 }, hg);
      readout(P);
      $('nv-normal').textContent = 'undefined (∇d = 0)';
      $('nv-error').textContent = '—';
      $('nv-error').classList.remove('bad');
      return;
    }
    const n = [P.normal[0], -P.normal[1]];
    // the arrow (and its label, 24 px beyond) stays inside the figure: shortened
    // where the point is near an edge, never below 30 px
    const fit = Math.min(
      n[0] > 0 ? (plane.w - 24 - p[0]) / n[0] : n[0] < 0 ? (24 - p[0]) / n[0] : Infinity,
      n[1] > 0 ? (plane.h - 24 - p[1]) / n[1] : n[1] < 0 ? (24 - p[1]) / n[1] : Infinity,
    );
    const len = Math.max(30, Math.min(0.26 * plane.h, fit));
    const tan = [n[1], -n[0]];
    el('line', { class: 'tangent', x1: p[0] - tan[0] * 2000, y1: p[1] - tan[1] * 2000, x2: p[0] + tan[0] * 2000, y2: p[1] + tan[1] * 2000, stroke: C.muted, 'stroke-width': 1, 'stroke-dasharray': '5 4' }, g);
    const L = plane.px(P.left.p), Rr = plane.px(P.right.p), B = plane.px(P.below.p), A = plane.px(P.above.p);
    el('line', { class: 'stencil', x1: L[0], y1: L[1], x2: Rr[0], y2: Rr[1], stroke: C.px, 'stroke-width': 1.4, 'stroke-dasharray': '3 2' }, g);
    el('line', { class: 'stencil', x1: B[0], y1: B[1], x2: A[0], y2: A[1], stroke: C.py, 'stroke-width': 1.4, 'stroke-dasharray': '3 2' }, g);
    const gx = [p[0] + n[0] * len, p[1]], gy = [p[0], p[1] + n[1] * len], tip = [p[0] + n[0] * len, p[1] + n[1] * len];
    if (Math.abs(n[0] * len) > 8) arrow(g, p, gx, C.px, 1.4, 'component component-x');
    if (Math.abs(n[1] * len) > 8) arrow(g, p, gy, C.py, 1.4, 'component component-y');
    el('line', { x1: gx[0], y1: gx[1], x2: tip[0], y2: tip[1], stroke: C.muted, 'stroke-width': 0.8, 'stroke-dasharray': '2 3' }, g);
    el('line', { x1: gy[0], y1: gy[1], x2: tip[0], y2: tip[1], stroke: C.muted, 'stroke-width': 0.8, 'stroke-dasharray': '2 3' }, g);
    // the reference normal (ε → 0) as a faint guide, when the estimate has drifted
    if (P.error_degrees > 0.5) {
      const rn = [P.reference_normal[0], -P.reference_normal[1]];
      el('line', { class: 'reference', x1: p[0], y1: p[1], x2: p[0] + rn[0] * len, y2: p[1] + rn[1] * len, stroke: C.hit, 'stroke-opacity': 0.35, 'stroke-width': 2, 'stroke-dasharray': '6 4' }, g);
    }
    arrow(g, p, tip, C.hit, 3, 'normal');
    label(g, [tip[0] + n[0] * 14, tip[1] + n[1] * 14 + 4], 'n', C.hit, 'middle', 14);
    // each value beside its probe, on the side away from the normal so the arrows never cover it
    const sx = n[0] >= 0 ? -1 : 1, sy = n[1] >= 0 ? -1 : 1;
    const side = sx > 0 ? 'start' : 'end';
    const probes = [
      [P.left, C.px, 'left', 'd(p−εx)', [-8, sy * 16 + 4], 'end'],
      [P.right, C.px, 'right', 'd(p+εx)', [8, sy * 16 + 4], 'start'],
      [P.below, C.py, 'below', 'd(p−εy)', [sx * 10, 16], side],
      [P.above, C.py, 'above', 'd(p+εy)', [sx * 10, -8], side],
    ];
    // (on a narrow figure the four values would overlap: the readout beside lists them)
    const labelled = plane.w >= 480;
    // (probes drawn smaller where they sit close to the point, a small figure or
    // a small ε, so that they cover each other and the point's handle less)
    const pr = clamp(plane.len(S.eps) - 8, 2.5, 5);
    for (const [s, col, which, name, at, anchor] of probes) {
      const c = plane.px(s.p);
      el('circle', { class: `probe ${which}`, cx: c[0], cy: c[1], r: pr, fill: col, stroke: '#fff', 'stroke-width': pr < 4 ? 1 : 1.5 }, g);
      if (labelled) label(g, [c[0] + at[0], c[1] + at[1]], `${name} = ${sgn(s.d, 3)}`, col, anchor, 11.5);
    }
    el('circle', { class: 'handle point', 'data-drag': 'point', id: 'normal-point-handle', cx: p[0], cy: p[1], r: 7, fill: '#000', stroke: '#fff', 'stroke-width': 1.8 }, hg);
    readout(P);
    $('nv-normal').textContent = `(${sgn(P.normal[0], 3)}, ${sgn(P.normal[1], 3)})`;
    $('nv-error').textContent = `${fix(P.error_degrees, 2)}°`;
    $('nv-error').classList.toggle('bad', P.error_degrees > 1);
  }

  function readout(P) {
    $('nv-left').textContent = sgn(P.left.d, 4); $('nv-right').textContent = sgn(P.right.d, 4);
    $('nv-below').textContent = sgn(P.below.d, 4); $('nv-above').textContent = sgn(P.above.d, 4);
    $('nv-grad').textContent = `(${sgn(P.gradient[0], 3)}, ${sgn(P.gradient[1], 3)})`;
    $('nv-len').textContent = fix(P.gradient_length, 4);
  }

  plane.onDrag = (d, p) => { want = p; request(); };
  const outs = () => { $('normal-eps-out').textContent = pretty(S.eps); $('normal-eps').setAttribute('aria-valuetext', `ε = ${pretty(S.eps)}`); };
  // the shape's view, widened for offsets above 0.25 so that the probes (up to ε
  // from the point) and their values stay on the figure; whether it changed
  function fitWorld() {
    const v = SHAPES[S.shape].view, g = Math.max(0, S.eps - 0.25) * 1.2;
    const world = [v[0] - g, v[1] - g, v[2] + g, v[3] + g];
    if (world.every((x, i) => x === plane.world[i])) return false;
    plane.world = world;
    return true;
  }
  $('normal-eps').addEventListener('input', (e) => {
    S.eps = +(10 ** e.target.value).toPrecision(2); outs();
    if (fitWorld()) { plane.layout(); plane.refreshField(); }
    request();
  });
  $('normal-shape').addEventListener('change', (e) => {
    S.shape = e.target.value; want = SHAPES[S.shape].point;
    fitWorld(); plane.layout(); plane.refreshField(); request();
  });
  $('normal-reset').addEventListener('click', () => {
    S.shape = 'unit-circle'; S.eps = 0.12; $('normal-shape').value = S.shape; $('normal-eps').value = Math.log10(S.eps);
    want = SHAPES[S.shape].point; outs(); fitWorld(); plane.layout(); plane.refreshField(); request();
  });
  $('normal-svg-dl').addEventListener('click', async () => {
    await downloadFigure('normal.svg', { kind: 'normal', scene: SHAPES[S.shape].scene, point: S.point, probe_eps: S.eps }, null);
  });
  outs();
  return {
    show() { plane.layout(); plane.refreshField(); request(); },
    resize() { plane.layout(); plane.refreshField(); draw(); },
  };
}

// ---- panel 4: the live 3D preview ---------------------------------------------------------------

const v3 = {
  sub: (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]],
  add: (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]],
  mul: (a, s) => [a[0] * s, a[1] * s, a[2] * s],
  len: (a) => Math.hypot(a[0], a[1], a[2]),
  norm: (a) => { const l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; },
  cross: (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]],
};

function renderPanel(starters, startName) {
  let served = null;
  const canvas = $('render-canvas'), ctx = canvas.getContext('2d');
  const R = {
    // `cam`: the view; `moved`: whether the user moved it off the scene's own camera
    // (only then is it sent: a script's camera outside the range a request may
    // carry still renders, and the view follows the script when it changes)
    script: '', good: null, bad: null, cam: null, sceneCam: null, moved: false, mode: 'shaded', channel: 'tab-' + Math.random().toString(36).slice(2, 10),
    inflight: false, dirty: false, refine: 0, drawn: 0, lastFull: null, seq: 0,
  };
  const onInput = debounce((v) => { R.script = v; frame(); if (served) served.changed(); }, 300);
  const editor = makeEditor($('render-editor'), { onInput, onSave: () => served && served.save() });

  // the start menu: the served file (if it is a 3D scene) and the standard scenes
  const sel = $('render-start');
  for (const s of starters) el('option', { value: s.name }, sel, `${s.name} — standard scene`);
  // (unsaved edits of the served file are replaced only when the user says so)
  let picked = sel.value;
  sel.addEventListener('change', () => {
    if (served && served.dirty() && !confirm(`Discard the unsaved edits to ${served.name}?`)) { sel.value = picked; return; }
    picked = sel.value;
    if (sel.value === '@served') { if (served) served.load(); return; }
    const s = starters.find((x) => x.name === sel.value);
    if (s) setScript(s.script, true);
  });

  function setScript(text, resetView) {
    onInput.cancel();
    if (resetView) editor.load(text); else editor.value = text;
    R.script = text;
    if (resetView) { R.cam = null; R.sceneCam = null; R.moved = false; }
    // (a standard scene in the editor of a served file is an unsaved change)
    if (served) served.changed();
    frame();
  }

  function size(scale) {
    const r = canvas.getBoundingClientRect();
    let w = Math.round(r.width), h = Math.round(r.height);
    const k = Math.min(1, 1280 / w, 720 / h);
    w = Math.max(16, Math.round(w * k * scale)); h = Math.max(9, Math.round(h * k * scale));
    return [w, h];
  }

  async function send(scale, full) {
    const [w, h] = size(scale);
    // while the editor's script is broken, a new view (an orbit, a zoom) draws
    // the last good script, and its error stays up
    const script = R.script === R.bad && R.good !== null ? R.good : R.script;
    const body = { script, width: w, height: h, mode: R.mode, channel: R.channel, preview: !full };
    if (R.cam && R.moved) body.camera = R.cam;
    const t0 = performance.now();
    // every request supersedes the ones before it: a late answer to an older one
    // (a full frame of the last good script, finishing after the error of a newer
    // script came back) must neither draw nor clear that error
    const id = ++R.seq;
    let res;
    try { res = await api('/api/render', body); } catch (e) { e.seq = id; e.script = script; throw e; }
    const stats = JSON.parse(res.headers.get('x-sdfray-stats') || '{}');
    const bmp = await createImageBitmap(await res.blob());
    if (id !== R.seq) return;
    const rect = canvas.getBoundingClientRect();
    const dpr = Math.min(2, window.devicePixelRatio || 1);
    canvas.width = Math.round(rect.width * dpr); canvas.height = Math.round(rect.height * dpr);
    ctx.imageSmoothingEnabled = true; ctx.imageSmoothingQuality = 'high';
    ctx.drawImage(bmp, 0, 0, canvas.width, canvas.height);
    R.drawn++; canvas.dataset.frames = R.drawn; canvas.dataset.last = full ? 'full' : 'preview';
    canvas.classList.remove('stale');
    // a new scene camera (another scene, or its camera line changed): take it as the view
    const sc = JSON.stringify(stats.scene_camera);
    if (sc !== R.sceneCam) {
      const hadOverride = body.camera !== undefined;
      R.sceneCam = sc; R.cam = structuredClone(stats.scene_camera); R.moved = false;
      if (hadOverride) R.dirty = true; // drawn with the old view: draw the scene's own next
    }
    R.good = script;
    if (script === R.script) { R.bad = null; hideError($('render-error'), editor); }
    showStats(stats, performance.now() - t0, full, script === R.script);
  }

  // The depth and steps views' scales, as the renderer colours them: depth
  // grey 1 − √(t / max distance) (white at the eye, black at the range and
  // where a ray missed), steps the heat map of ln(1 + steps) / ln(1 + max
  // steps) (its stops, `sdfray_render::color::heatmap`'s, are in the style sheet).
  function showScale(s) {
    const box = $('render-scale'); clear(box);
    box.hidden = R.mode !== 'depth' && R.mode !== 'steps';
    if (box.hidden) return;
    const depth = R.mode === 'depth';
    el('span', {}, box, depth ? 'at the eye' : '0 steps');
    // (the gradients are in the style sheet: the page's policy allows no inline style)
    el('span', { class: `bar ${R.mode}` }, box, '');
    el('span', {}, box, depth ? `${pretty(s.max_distance)} away` : `${s.march_max_steps} (max steps)`);
    el('span', { class: 'note' }, box, depth
      ? `grey 1 − √(t / ${pretty(s.max_distance)}): half grey at ${pretty(s.max_distance / 4)}; black where a ray missed`
      : `the steps each pixel's ray took, of at most ${s.march_max_steps}, on a log scale: half way at ${Math.round(Math.sqrt(1 + s.march_max_steps) - 1)}`);
  }

  // (`current`: the frame is of the editor's script, so the warnings' lines are its lines)
  function showStats(s, wall, full, current) {
    showScale(s);
    const box = $('render-stats'); clear(box);
    const item = (k, v, title) => { const sp = el('span', title ? { title } : {}, box, `${k} `); el('b', {}, sp, v); };
    item('steps/ray', fix(s.mean_steps, 1), 'field evaluations per primary ray, on average (the march\'s steps)');
    item('max', String(s.max_steps), 'the most steps any primary ray took');
    item('hits', `${fix(100 * s.hits / Math.max(1, s.rays), 0)}%`, 'primary rays that hit a surface');
    // (rays that ran out of steps are drawn as misses: the sky where a surface may be)
    if (s.out_of_steps > 0) item('out of steps', `${fix(100 * s.out_of_steps / Math.max(1, s.rays), 1)}%`, 'primary rays that ran out of steps before they hit or left the range (rays that graze a surface creep): drawn as misses; raise max_steps, and see where in the steps view');
    item('frame', `${s.width}×${s.height}${full ? '' : ' (preview)'}`);
    item('spp', String(s.spp), 'samples per pixel');
    item('render', `${fix(s.render_ms, 1)} ms`, 'time the renderer took');
    item('round trip', `${fix(wall, 1)} ms`, 'time from request to image, the script and the transfer included');
    // (a union takes its flattest part's bound and scales steeper parts down to
    // it: the steepest part's own bound is what shrinks the steps near it)
    if (s.lipschitz !== 1 || s.steepest > s.lipschitz) {
      const both = s.steepest > s.lipschitz ? ` (steepest part ${pretty(s.steepest)})` : '';
      item('L', pretty(s.lipschitz) + both, 'the Lipschitz bound: the field changes by at most L per unit of distance, so each step is d / L. A union takes its flattest part\'s bound and scales steeper parts down to it, so steps shrink only near the steep ones.');
    }
    // (as `sdfray render` warns: near a steep part every step is divided by its L,
    // and rays stop where d / L < ε)
    const steepAt = current && s.steep_line > 0 ? `line ${s.steep_line}: ` : '';
    if (s.steepest > 100) {
      const w = el('span', { class: 'steep', title: `${steepAt}Part of the field has Lipschitz bound ${pretty(s.steepest)}: near it every step is divided by that bound, and a ray stops where d / L < ε, so expect false hits in front of it. A non-uniform scale or a strong twist or bend makes a part steep.` }, box, '');
      el('b', {}, w, `${steepAt}steep part: rays stop short of it`);
    }
    // the other warnings `sdfray render` gives: the gist shown (with the line of
    // the script it is about, marked in the gutter too), the whole as a tooltip
    const lines = current ? s.warning_lines || [] : [];
    (s.warnings || []).forEach((text, i) => {
      const whole = text.replace(/^warning: /, '');
      const at = lines[i] > 0 ? `line ${lines[i]}: ` : '';
      const w = el('span', { class: 'steep warning', title: at + whole }, box, '');
      el('b', {}, w, at + whole.split(/ \(|: /)[0]);
      // (an orbit that went under the floor: the way back)
      if (R.moved && /^the camera is (inside a shape|on a surface)/.test(whole)) el('span', {}, w, ' (Reset view, or double-click, goes back to the scene\'s camera)');
    });
    editor.markWarnings(current && s.steepest > 100 ? [...lines, s.steep_line] : lines);
    box.dataset.renderMs = s.render_ms;
  }

  function fail(e) {
    if (e.status === 409) return; // superseded by a newer frame: nothing to show
    if (e.seq !== undefined && e.seq !== R.seq) return; // an older request's error
    // (a script the scene language refused, which its errors' line says, not a
    // camera out of range: views of it draw the last good one)
    if (e.info && e.info.line !== undefined && e.script === R.script) R.bad = R.script;
    canvas.classList.add('stale');
    editor.markWarnings([]);
    showError($('render-error'), editor, e);
  }

  // a quick low-resolution frame now, the full one once the view is still
  function frame() { R.dirty = true; pump(); }
  function pump() {
    if (R.inflight || !R.dirty || canvas.offsetParent === null) return;
    R.dirty = false; R.inflight = true; $('render-busy').hidden = false;
    clearTimeout(R.refine);
    send(0.34, false).then(() => {
      clearTimeout(R.refine);
      R.refine = setTimeout(() => {
        if (R.inflight || R.dirty) return;
        $('render-busy').hidden = false;
        send(1, true).catch(fail).finally(() => { if (!R.inflight) $('render-busy').hidden = true; });
      }, 220);
    }).catch(fail).finally(() => {
      R.inflight = false;
      if (R.dirty) pump(); else $('render-busy').hidden = true;
    });
  }

  // orbit, pan, zoom
  let drag = null;
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    if (!R.cam) return;
    canvas.setPointerCapture(e.pointerId); canvas.classList.add('dragging');
    drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey || e.button === 1 };
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag || !R.cam) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y; drag.x = e.clientX; drag.y = e.clientY;
    move(dx, dy, drag.pan);
  });
  // a moved view stays where a request may carry it: a move that would take it
  // out of that range is not made (a scene's own camera may start outside it)
  const CAM_RANGE = 1e6;
  const inRange = (c) => [...c.eye, ...c.target].every((x) => Math.abs(x) <= CAM_RANGE);
  function keepInRange(before) {
    if (inRange(R.cam)) return true;
    // a move out of range is not made; one from a scene's own camera that starts
    // outside it brings the eye in toward the target (if the target is inside)
    const t = R.cam.target;
    if (inRange(before) || !t.every((x) => Math.abs(x) <= CAM_RANGE)) { R.cam = before; return false; }
    for (let i = 0; i < 64 && !inRange(R.cam); i++) R.cam.eye = v3.add(t, v3.mul(v3.sub(R.cam.eye, t), 0.5));
    return inRange(R.cam);
  }
  // orbit (or pan) by a pointer's movement in pixels
  function move(dx, dy, pan) {
    const before = structuredClone(R.cam);
    const c = R.cam, off = v3.sub(c.eye, c.target), r = v3.len(off);
    if (pan) {
      const f = v3.norm(v3.sub(c.target, c.eye)), right = v3.norm(v3.cross(f, c.up || [0, 1, 0])), up = v3.cross(right, f);
      const hpx = canvas.getBoundingClientRect().height;
      const k = c.view_height ? c.view_height / hpx : 2 * r * Math.tan((c.fov || 45) * Math.PI / 360) / hpx;
      const d = v3.add(v3.mul(right, -dx * k), v3.mul(up, dy * k));
      c.eye = v3.add(c.eye, d); c.target = v3.add(c.target, d);
    } else {
      let yaw = Math.atan2(off[0], off[2]), pitch = Math.asin(clamp(off[1] / r, -1, 1));
      yaw -= dx * 0.008; pitch = clamp(pitch + dy * 0.008, -1.45, 1.45);
      c.eye = v3.add(c.target, [r * Math.cos(pitch) * Math.sin(yaw), r * Math.sin(pitch), r * Math.cos(pitch) * Math.cos(yaw)]);
    }
    if (!keepInRange(before)) return;
    R.moved = true;
    frame();
  }
  const endDrag = () => { drag = null; canvas.classList.remove('dragging'); };
  canvas.addEventListener('pointerup', endDrag);
  canvas.addEventListener('pointercancel', endDrag);
  canvas.addEventListener('wheel', (e) => {
    if (!R.cam) return;
    e.preventDefault();
    zoom(e.deltaY);
  }, { passive: false });
  // zoom by a wheel's delta
  function zoom(deltaY) {
    const before = structuredClone(R.cam);
    const f = Math.exp(clamp(deltaY, -200, 200) * 0.0015), c = R.cam;
    if (c.view_height) c.view_height = clamp(c.view_height * f, 1e-3, 1e5);
    else {
      // the eye's distance to the target stays in [1e-3, 1e5]: closer, eye and
      // target would meet (and a zero offset never grows back); farther, the
      // camera leaves the range the API accepts
      const off = v3.sub(c.eye, c.target), d = Math.hypot(...off);
      // (a scene's own camera may start outside that range: it only moves toward it)
      c.eye = v3.add(c.target, v3.mul(off, clamp(d * f, Math.min(1e-3, d), Math.max(1e5, d)) / d));
    }
    if (!keepInRange(before)) return;
    R.moved = true;
    frame();
  }
  // the keyboard: the arrow keys orbit (with Shift, pan), + and − zoom, 0 resets
  canvas.tabIndex = 0;
  canvas.setAttribute('aria-label', '3D preview: arrow keys orbit, Shift+arrows pan, + and − zoom, 0 resets the view');
  canvas.addEventListener('keydown', (e) => {
    if (!R.cam) return;
    const arrows = { ArrowLeft: [-24, 0], ArrowRight: [24, 0], ArrowUp: [0, -24], ArrowDown: [0, 24] };
    if (arrows[e.key]) move(...arrows[e.key], e.shiftKey);
    else if (e.key === '+' || e.key === '=') zoom(-120);
    else if (e.key === '-' || e.key === '_') zoom(120);
    else if (e.key === '0') resetView();
    else return;
    e.preventDefault();
  });
  const resetView = () => { if (R.sceneCam) { R.cam = JSON.parse(R.sceneCam); R.moved = false; frame(); } };
  canvas.addEventListener('dblclick', resetView);
  $('render-reset').addEventListener('click', resetView);
  $('render-mode').addEventListener('click', (e) => {
    const v = e.target.dataset.value; if (!v) return;
    R.mode = v; for (const b of $('render-mode').children) b.classList.toggle('on', b.dataset.value === v);
    frame();
  });

  const start = starters.find((s) => s.name === startName) || starters[0];
  let started = false;
  return {
    editor, setScript, attach(f) { served = f; },
    addServed(name) { el('option', { value: '@served' }, sel, `${name} — served file`); sel.insertBefore(sel.lastChild, sel.firstChild); sel.value = picked = '@served'; },
    show() {
      if (!started) { started = true; if (!R.script) { sel.value = start.name; setScript(start.script, true); } else frame(); }
      else frame();
    },
    resize() { frame(); },
    // (an imported file changed: the editor's script renders anew, even one that
    // failed before: the change may be what it was missing)
    refresh() { if (started) { R.bad = null; frame(); } },
  };
}

// ---- the served file: reload on change, save back -----------------------------------------------

function servedFile(info, getEditor, setText, save, banner, refresh) {
  const badge = $('served-badge');
  // `version` and `base`: the file's version and text the editor's text is based
  // on (a save sends that version); `disk` and `diskVersion`: the file's latest
  // text (null while it cannot be read: then everything in the editor is unsaved)
  // and its version, which the Save button compares the editor with
  let version = info.version, base = null, disk = null, diskVersion = info.version;
  // whether the banner warns of a conflict with the file (it goes once the editor
  // holds the file's text again)
  let conflict = false;
  // (nothing is unsaved before the file was first loaded)
  let loaded = false;
  const S = {
    name: info.name,
    /** Whether the editor holds edits the file does not have. */
    dirty() { return loaded && (disk === null || getEditor().value !== disk); },
    async load() {
      const s = await api('/api/source');
      version = diskVersion = s.version; disk = s.text; loaded = true;
      // (a file that cannot be read: the editor's text is what edits start from)
      base = s.text ?? getEditor().value;
      if (s.text !== null) setText(s.text);
      banner.hidden = true; conflict = false;
      if (s.text === null) notice(`${info.name}: ${s.error}`, []);
      S.changed();
    },
    changed() {
      // the editor holds the file's text again (edited back by hand): it is based
      // on the file's version now, and a warning of a conflict is over
      if (disk !== null && getEditor().value === disk) {
        version = diskVersion; base = disk;
        if (conflict) { banner.hidden = true; conflict = false; }
      }
      const dirty = S.dirty();
      save.classList.toggle('clean', !dirty);
      save.textContent = dirty ? 'Save' : 'Saved';
      badge.dataset.dirty = dirty;
    },
    async save() {
      try {
        const s = await api('/api/source', { text: getEditor().value, version }, 'PUT');
        version = diskVersion = s.version; base = disk = s.text; banner.hidden = true; conflict = false; S.changed();
      } catch (e) {
        notice(`Not saved: ${e.message}`, e.status === 409 ? [['Load the file', () => S.load()]] : [], e.status === 409);
      }
    },
  };
  function notice(text, actions, isConflict = false) {
    clear(banner); el('span', {}, banner, text);
    for (const [name, fn] of actions) { const b = el('button', {}, banner, name); b.addEventListener('click', fn); }
    const x = el('button', { class: 'ghost' }, banner, 'Dismiss'); x.addEventListener('click', () => { banner.hidden = true; conflict = false; });
    banner.hidden = false; conflict = isConflict;
  }
  // leaving the page (reload, back, closing the tab) with unsaved edits asks first
  window.addEventListener('beforeunload', (e) => { if (S.dirty()) { e.preventDefault(); e.returnValue = ''; } });
  badge.hidden = false; clear(badge);
  badge.appendChild(document.createTextNode('editing ')); el('b', {}, badge, info.name);
  save.hidden = false;
  save.addEventListener('click', () => S.save());
  // long poll: the server answers when the file changes on disk. `seen` is the
  // last version heard of. With unsaved edits, `version` stays behind, so that
  // saving over the change on disk is refused (409) instead of losing it
  // (`imports` counts changes of the files that scripts have imported: the view
  // runs the editor's script again, since what it shows may come from them)
  (async () => {
    let seen = version, imports = null;
    for (;;) {
      try {
        if (imports === null) imports = (await api('/api/source')).imports;
        const s = await api(`/api/source?wait=${seen}&imports=${imports}`);
        const importsChanged = s.imports !== imports;
        imports = s.imports;
        if (s.version === seen) { if (importsChanged) refresh(); continue; }
        seen = s.version;
        const edited = base !== null && getEditor().value !== base;
        const fresh = s.text !== disk;
        // (a reload below runs the new text, imports and all: one run, not two)
        if (importsChanged && !(s.text !== null && !edited && fresh)) refresh();
        // (gone or unreadable: the editor keeps its text, all of it unsaved, and a
        // Save writes it back, since nothing on disk would be lost)
        if (s.text === null) {
          version = diskVersion = s.version; disk = null;
          notice(`${info.name}: ${s.error}`, []); S.changed(); continue;
        }
        disk = s.text; diskVersion = s.version;
        if (!edited) {
          // nothing unsaved: the editor follows the file
          version = s.version; base = s.text;
          if (fresh) { setText(s.text); notice(`Reloaded ${info.name}: it changed on disk.`, []); }
        } else if (s.text === base) {
          // back to the text the edits started from (a touch): saving loses nothing
          version = s.version;
        } else {
          const [text, v] = [s.text, s.version];
          notice(`${info.name} changed on disk; saving now would overwrite that change.`, [['Load it', () => { version = v; base = disk = text; setText(text); banner.hidden = true; conflict = false; S.changed(); }]], true);
        }
        S.changed();
      } catch { await sleep(2000); }
    }
  })();
  return S;
}

// ---- tabs and start-up -----------------------------------------------------------------------------

async function main() {
  const info = await api('/api/info');
  const lib = await api('/api/scenes');
  const served = info.served;
  const panels = {};
  panels.stepping = steppingPanel();
  // (a file that does not run yet opens where it probably belongs)
  const servedIs2d = served && (served.kind === 'figure' || (served.kind === 'error' && served.likely === 'figure'));
  panels.scene = scenePanel(lib.scene_2d);
  panels.normal = normalPanel();
  panels.render = renderPanel(lib.scenes, info.start_scene || 'showcase');
  if (served) {
    const target = servedIs2d ? panels.scene : panels.render;
    const ids = servedIs2d ? ['scene-save', 'scene-banner'] : ['render-save', 'render-banner'];
    const file = servedFile(served, () => target.editor, (t) => target.setScript(t, false), $(ids[0]), $(ids[1]), () => target.refresh());
    target.attach(file);
    // Ctrl+S (⌘S) saves from anywhere on the file's panel, not only in its editor
    // (which handles it first), instead of the browser's "save page as"
    document.addEventListener('keydown', (e) => {
      if (!(e.ctrlKey || e.metaKey) || e.shiftKey || e.key.toLowerCase() !== 's' || e.defaultPrevented) return;
      if (document.body.dataset.panel !== (servedIs2d ? 'scene' : 'render')) return;
      e.preventDefault(); file.save();
    });
    if (servedIs2d) $('scene-file-label').textContent = `(${served.name})`;
    else panels.render.addServed(served.name);
    await file.load();
  }

  const shown = new Set();
  function route() {
    let name = location.hash.replace('#', '') || (served ? (servedIs2d ? 'scene' : 'render') : info.start_scene ? 'render' : 'stepping');
    if (!panels[name]) name = 'stepping';
    for (const sec of document.querySelectorAll('section.panel')) sec.hidden = sec.dataset.panel !== name;
    for (const a of document.querySelectorAll('.tabs a')) {
      const on = a.dataset.panel === name;
      a.classList.toggle('on', on); a.setAttribute('aria-selected', String(on)); a.tabIndex = on ? 0 : -1;
    }
    panels[name].show();
    shown.add(name);
    document.body.dataset.panel = name;
  }
  window.addEventListener('hashchange', route);
  // the tabs as a tab list: Space or Enter opens one, the arrow keys move between them
  const tabs = [...document.querySelectorAll('.tabs a')];
  document.querySelector('.tabs').addEventListener('keydown', (e) => {
    const i = tabs.indexOf(document.activeElement);
    if (i < 0) return;
    let to = null;
    if (e.key === ' ' || e.key === 'Enter') to = i;
    else if (e.key === 'ArrowRight') to = (i + 1) % tabs.length;
    else if (e.key === 'ArrowLeft') to = (i + tabs.length - 1) % tabs.length;
    else if (e.key === 'Home') to = 0;
    else if (e.key === 'End') to = tabs.length - 1;
    if (to === null) return;
    e.preventDefault();
    tabs[to].focus();
    location.hash = tabs[to].dataset.panel;
  });
  // the toggle buttons (marcher, view mode) say which one is on
  const pressed = (b) => b.setAttribute('aria-pressed', String(b.classList.contains('on')));
  for (const b of document.querySelectorAll('.seg button')) {
    pressed(b);
    new MutationObserver(() => pressed(b)).observe(b, { attributes: true, attributeFilter: ['class'] });
  }
  window.addEventListener('resize', debounce(() => {
    const name = document.body.dataset.panel; if (panels[name]) panels[name].resize();
  }, 150));
  route();
  document.body.dataset.ready = 'true';
}

main().catch((e) => {
  document.body.dataset.ready = 'error';
  const box = el('div', { class: 'error' }, document.querySelector('main'));
  box.textContent = `The explorer could not start: ${e.message}`;
});
