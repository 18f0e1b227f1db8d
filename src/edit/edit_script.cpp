#include "edit/edit_assets.h"

namespace relight::edit {

const char* const kEditStyle = R"CSS(
body { font: 14px/1.4 system-ui, sans-serif; margin: 0 16px 40px; color: #222; background: #fafafa; }
header h1 { font-size: 20px; margin: 12px 0 2px; }
header p { margin: 0 0 8px; color: #555; }
#toolbar { position: sticky; top: 0; z-index: 2; background: #eee; border: 1px solid #ccc;
  padding: 6px 10px; display: flex; flex-wrap: wrap; gap: 14px; align-items: center; }
#toolbar label { white-space: nowrap; }
#toolbar input[type=number] { width: 4.5em; }
.cond { margin: 14px 0; padding: 8px; background: #fff; border: 1px solid #ddd; }
.cond h2 { font-size: 16px; margin: 0 0 4px; }
.cond h2 small { font-weight: normal; color: #666; }
.cond .note { color: #777; font-size: 12px; }
.cond canvas { display: block; image-rendering: pixelated; cursor: crosshair; touch-action: none;
  margin: 6px 0; background: #000; }
.lights { margin: 2px 0; padding-left: 20px; font-size: 13px; }
.lights button { font-size: 11px; margin-left: 6px; }
#export { margin-top: 20px; padding: 8px; background: #fff; border: 1px solid #ddd; }
#exported-manifest { max-height: 300px; overflow: auto; background: #f4f4f4; padding: 6px; }
#warnings { color: #a40; }
)CSS";

const char* const kEditBody = R"HTML(<div id="toolbar">
<span>Tool:
<label><input type="radio" name="tool" id="tool-paint" value="paint" checked> paint</label>
<label><input type="radio" name="tool" id="tool-erase" value="erase"> erase</label>
<label><input type="radio" name="tool" id="tool-point" value="point"> add point</label>
<label><input type="radio" name="tool" id="tool-rect" value="rect"> add rectangle</label>
<label><input type="radio" name="tool" id="tool-move" value="move"> move</label>
<label><input type="radio" name="tool" id="tool-delete" value="delete"> delete</label></span>
<label>brush radius <input type="number" id="brush-radius" min="0.5" max="200" step="0.1" value="3"> px</label>
<label>mask set <select id="mask-set"></select></label>
<label>new set <input type="text" id="new-set" size="10" pattern="[A-Za-z0-9_.-]+" placeholder="name">
<button id="add-set" type="button">add</button></label>
<label><input type="checkbox" id="show-masks" checked> masks</label>
<label><input type="checkbox" id="show-lights" checked> lights</label>
<button id="export-button" type="button">Export manifest and masks</button>
</div>
<p>Paint and erase masks with the brush (radius in lat-long pixels); add, move and delete light
points and rectangles; set each condition's role. <b>Export</b> writes the capture manifest (its
<code>conditions:</code> and <code>mask_sets:</code> rewritten, every other line kept) and every mask
of every set as PNG: save them beside the manifest under the paths shown, then run
<code>relight-pipeline validate</code>.</p>
<main id="conditions"></main>
<section id="export"><h2>Export</h2><p id="warnings"></p><ul id="downloads"></ul>
<pre id="exported-manifest"></pre></section>)HTML";

const char* const kEditScript = R"JS(
(function () {
'use strict';
const D = JSON.parse(document.getElementById('edit-data').textContent);
const W = D.width, H = D.height;
const S = Math.max(1, Math.floor(720 / W));  // CSS pixels per grid pixel
const ROLES = ['normal', 'reference', 'dark_room'];
const log = [];
const state = { tool: 'paint', radius: 3, set: 0, sets: [], conds: [], drag: null };

// ---- data -------------------------------------------------------------------------------
function decodeBits(b64) {
  const s = atob(b64), out = new Uint8Array(W * H);
  for (let p = 0; p < W * H; ++p) out[p] = (s.charCodeAt(p >> 3) >> (7 - (p & 7))) & 1;
  return out;
}
for (const set of D.mask_sets) {
  const masks = new Map();
  for (const m of set.masks)
    masks.set(m.condition, { path: m.path, bits: decodeBits(m.bits), existed: true });
  state.sets.push({ name: set.name, dir: set.dir, masks: masks, existed: true });
}
if (state.sets.length === 0) state.sets.push({ name: 'low_freq', dir: 'masks/low_freq', masks: new Map(), existed: false });
D.conditions.forEach(function (c, k) {
  state.conds.push({ id: c.id, role: c.role, lights: c.lights.map(function (l, i) {
    return Object.assign({ orig: i, changed: false }, l); }) });
});

// ---- geometry: lat-long grid pixels (u right, v down; DESIGN's phi = 2 pi u / W - pi) --------
function lightUV(l) {
  if (l.kind === 'direction') return { u: (l.phi + 180) / 360 * W, v: l.theta / 180 * H };
  if (l.kind === 'pixel') return { u: Math.floor(l.x) + 0.5, v: Math.floor(l.y) + 0.5 };
  if (l.kind === 'rect') return { u: l.x + l.w / 2, v: l.y + l.h / 2 };
  if (l.u !== undefined) return { u: l.u, v: l.v };
  return null;
}
function setLightUV(l, u, v) {
  u = Math.min(Math.max(u, 0), W - 1e-6); v = Math.min(Math.max(v, 0), H);
  if (l.kind === 'direction') { l.phi = u / W * 360 - 180; l.theta = v / H * 180; }
  else if (l.kind === 'pixel') { l.x = Math.floor(u); l.y = Math.min(Math.floor(v), H - 1); }
  l.changed = true;
}
function toGrid(canvas, e) {
  const r = canvas.getBoundingClientRect();
  return { u: (e.clientX - r.left) * W / r.width, v: (e.clientY - r.top) * H / r.height,
           sx: r.width / W, sy: r.height / H };
}

// ---- masks -------------------------------------------------------------------------------
function maskOf(k, create) {
  const set = state.sets[state.set], id = state.conds[k].id;
  let m = set.masks.get(id);
  if (!m && create) {
    m = { path: (set.dir ? set.dir + '/' : '') + id + '.png', bits: new Uint8Array(W * H), existed: false };
    set.masks.set(id, m);
  }
  return m;
}
// Every pixel whose centre lies within `radius` of the segment a-b gets `value`.
function paintSegment(bits, a, b, radius, value) {
  const r2 = radius * radius;
  const i0 = Math.max(0, Math.floor(Math.min(a.u, b.u) - radius - 1));
  const i1 = Math.min(W - 1, Math.ceil(Math.max(a.u, b.u) + radius + 1));
  const j0 = Math.max(0, Math.floor(Math.min(a.v, b.v) - radius - 1));
  const j1 = Math.min(H - 1, Math.ceil(Math.max(a.v, b.v) + radius + 1));
  const du = b.u - a.u, dv = b.v - a.v, len2 = du * du + dv * dv;
  for (let j = j0; j <= j1; ++j) {
    for (let i = i0; i <= i1; ++i) {
      const cu = i + 0.5, cv = j + 0.5;
      let t = len2 > 0 ? ((cu - a.u) * du + (cv - a.v) * dv) / len2 : 0;
      t = Math.min(1, Math.max(0, t));
      const eu = cu - (a.u + t * du), ev = cv - (a.v + t * dv);
      if (eu * eu + ev * ev <= r2) bits[j * W + i] = value;
    }
  }
}

// ---- drawing -----------------------------------------------------------------------------
const panels = [];
const COLOURS = ['#ff4040', '#40c0ff'];
function draw(k) {
  const p = panels[k], ctx = p.ctx;
  ctx.imageSmoothingEnabled = false;
  ctx.fillStyle = '#000'; ctx.fillRect(0, 0, W * S, H * S);
  if (p.img && p.img.complete && p.img.naturalWidth > 0) ctx.drawImage(p.img, 0, 0, W * S, H * S);
  const m = maskOf(k, false);
  if (m && document.getElementById('show-masks').checked) {
    const data = p.overlay.createImageData(W, H);
    for (let q = 0; q < W * H; ++q) if (m.bits[q]) {
      data.data[4 * q] = 255; data.data[4 * q + 1] = 40; data.data[4 * q + 2] = 200; data.data[4 * q + 3] = 110;
    }
    p.overlay.putImageData(data, 0, 0);
    ctx.drawImage(p.overlayCanvas, 0, 0, W * S, H * S);
  }
  if (document.getElementById('show-lights').checked) {
    state.conds[k].lights.forEach(function (l, n) {
      ctx.strokeStyle = l.kind === 'ball_pixel' ? '#aaa' : COLOURS[n % 2]; ctx.lineWidth = 2;
      if (l.kind === 'rect') { ctx.strokeRect(l.x * S, l.y * S, l.w * S, l.h * S); return; }
      const at = lightUV(l); if (!at) return;
      ctx.beginPath(); ctx.arc(at.u * S, at.v * S, 6, 0, 2 * Math.PI); ctx.stroke();
      ctx.beginPath(); ctx.moveTo(at.u * S - 9, at.v * S); ctx.lineTo(at.u * S + 9, at.v * S);
      ctx.moveTo(at.u * S, at.v * S - 9); ctx.lineTo(at.u * S, at.v * S + 9); ctx.stroke();
    });
  }
  if (state.drag && state.drag.k === k && state.drag.kind === 'rect-new') {
    const r = rectFrom(state.drag.start, state.drag.at);
    ctx.strokeStyle = '#ff0'; ctx.setLineDash([4, 3]); ctx.strokeRect(r.x * S, r.y * S, r.w * S, r.h * S);
    ctx.setLineDash([]);
  }
  listLights(k);
}
function drawAll() { for (let k = 0; k < panels.length; ++k) draw(k); }
function describe(l) {
  const f = function (x) { return (Math.round(x * 100) / 100).toString(); };
  const name = l.name ? l.name + ': ' : '';
  if (l.kind === 'direction') return name + 'theta ' + f(l.theta) + ', phi ' + f(l.phi);
  if (l.kind === 'pixel') return name + 'pixel (' + l.x + ', ' + l.y + ')';
  if (l.kind === 'rect') return name + 'rectangle [' + [l.x, l.y, l.w, l.h].join(', ') + ']';
  if (l.kind === 'position') return name + 'position [' + l.position.join(', ') + '] (kept as written)';
  return name + 'ball pixel (' + l.x + ', ' + l.y + ') (kept as written)';
}
function listLights(k) {
  const ul = panels[k].list;
  ul.textContent = '';
  state.conds[k].lights.forEach(function (l, n) {
    const li = document.createElement('li');
    li.textContent = describe(l);
    const del = document.createElement('button');
    del.type = 'button'; del.textContent = 'delete'; del.className = 'del';
    del.addEventListener('click', function () { state.conds[k].lights.splice(n, 1); draw(k); });
    li.appendChild(del); ul.appendChild(li);
  });
}

// ---- tools -------------------------------------------------------------------------------
function rectFrom(a, b) {
  const x0 = Math.max(0, Math.floor(Math.min(a.u, b.u))), y0 = Math.max(0, Math.floor(Math.min(a.v, b.v)));
  const x1 = Math.min(W, Math.max(x0 + 1, Math.ceil(Math.max(a.u, b.u))));
  const y1 = Math.min(H, Math.max(y0 + 1, Math.ceil(Math.max(a.v, b.v))));
  return { x: x0, y: y0, w: x1 - x0, h: y1 - y0 };
}
function hit(k, g) {  // the light under grid point g (within 8 CSS pixels of a point)
  const lights = state.conds[k].lights;
  for (let n = lights.length - 1; n >= 0; --n) {
    const l = lights[n];
    if (l.kind === 'ball_pixel' || l.kind === 'position') continue;
    if (l.kind === 'rect') {
      if (g.u >= l.x && g.u <= l.x + l.w && g.v >= l.y && g.v <= l.y + l.h) return n;
      continue;
    }
    const at = lightUV(l);
    if (Math.hypot((at.u - g.u) * g.sx, (at.v - g.v) * g.sy) <= 8) return n;
  }
  return -1;
}
function down(k, e) {
  const canvas = panels[k].canvas, g = toGrid(canvas, e), lights = state.conds[k].lights;
  canvas.setPointerCapture(e.pointerId);
  log.push({ type: 'down', k: k, u: g.u, v: g.v, tool: state.tool });
  if (state.tool === 'paint' || state.tool === 'erase') {
    const m = maskOf(k, true), value = state.tool === 'paint' ? 1 : 0;
    paintSegment(m.bits, g, g, state.radius, value);
    state.drag = { k: k, kind: 'brush', last: g, value: value };
  } else if (state.tool === 'point') {
    lights.push({ kind: 'direction', theta: 0, phi: 0, orig: -1, changed: true });
    setLightUV(lights[lights.length - 1], g.u, g.v);
  } else if (state.tool === 'rect') {
    state.drag = { k: k, kind: 'rect-new', start: g, at: g };
  } else if (state.tool === 'move') {
    const n = hit(k, g);
    if (n >= 0) state.drag = { k: k, kind: 'move', n: n, last: g,
                               rect: lights[n].kind === 'rect' ? Object.assign({}, lights[n]) : null, start: g };
  } else if (state.tool === 'delete') {
    const n = hit(k, g);
    if (n >= 0) lights.splice(n, 1);
  }
  draw(k);
}
function move(k, e) {
  const d = state.drag;
  if (!d || d.k !== k) return;
  const canvas = panels[k].canvas;
  const events = e.getCoalescedEvents ? e.getCoalescedEvents() : [];
  for (const ev of events.length ? events : [e]) {
    const g = toGrid(canvas, ev);
    log.push({ type: 'move', k: k, u: g.u, v: g.v });
    if (d.kind === 'brush') { paintSegment(maskOf(k, true).bits, d.last, g, state.radius, d.value); d.last = g; }
    else if (d.kind === 'rect-new') d.at = g;
    else if (d.kind === 'move') {
      const l = state.conds[k].lights[d.n];
      if (d.rect) {
        l.x = Math.min(Math.max(0, d.rect.x + Math.round(g.u - d.start.u)), W - l.w);
        l.y = Math.min(Math.max(0, d.rect.y + Math.round(g.v - d.start.v)), H - l.h);
        l.changed = true;
      } else setLightUV(l, g.u, g.v);
    }
  }
  draw(k);
}
function up(k, e) {
  const d = state.drag;
  if (!d || d.k !== k) return;
  const g = toGrid(panels[k].canvas, e);
  log.push({ type: 'up', k: k, u: g.u, v: g.v });
  if (d.kind === 'brush') paintSegment(maskOf(k, true).bits, d.last, g, state.radius, d.value);
  if (d.kind === 'rect-new')
    state.conds[k].lights.push(Object.assign({ kind: 'rect', orig: -1, changed: true }, rectFrom(d.start, g)));
  state.drag = null;
  draw(k);
}
function setRole(k, role) {
  // One reference and at most one dark room: taking the role takes it from the other holder.
  state.conds.forEach(function (c, n) {
    if (n !== k && role !== 'normal' && c.role === role) { c.role = 'normal'; panels[n].role.value = 'normal'; }
  });
  state.conds[k].role = role;
  panels[k].role.value = role;
}

// ---- panels ------------------------------------------------------------------------------
const main = document.getElementById('conditions');
D.conditions.forEach(function (c, k) {
  const sec = document.createElement('section');
  sec.className = 'cond'; sec.id = 'cond-' + k; sec.dataset.id = c.id;
  const h = document.createElement('h2');
  h.textContent = c.id + ' ';
  const small = document.createElement('small'); small.textContent = c.description; h.appendChild(small);
  sec.appendChild(h);
  const label = document.createElement('label'); label.textContent = 'role ';
  const role = document.createElement('select'); role.id = 'role-' + k;
  for (const r of ROLES) { const o = document.createElement('option'); o.value = r; o.textContent = r; role.appendChild(o); }
  role.value = c.role;
  role.addEventListener('change', function () { setRole(k, role.value); });
  label.appendChild(role); sec.appendChild(label);
  const note = document.createElement('span'); note.className = 'note'; note.textContent = '  probe: ' + c.note;
  sec.appendChild(note);
  const canvas = document.createElement('canvas');
  canvas.id = 'canvas-' + k; canvas.width = W * S; canvas.height = H * S;
  canvas.style.width = (W * S) + 'px'; canvas.style.height = (H * S) + 'px';
  canvas.dataset.width = W; canvas.dataset.height = H;
  sec.appendChild(canvas);
  const list = document.createElement('ul'); list.className = 'lights'; list.id = 'lights-' + k;
  sec.appendChild(list);
  main.appendChild(sec);
  const overlayCanvas = document.createElement('canvas'); overlayCanvas.width = W; overlayCanvas.height = H;
  const p = { canvas: canvas, ctx: canvas.getContext('2d'), list: list, role: role, img: null,
              overlayCanvas: overlayCanvas, overlay: overlayCanvas.getContext('2d') };
  if (c.probe) { p.img = new Image(); p.img.onload = function () { draw(k); }; p.img.src = c.probe; }
  panels.push(p);
  canvas.addEventListener('pointerdown', function (e) { e.preventDefault(); down(k, e); });
  canvas.addEventListener('pointermove', function (e) { move(k, e); });
  canvas.addEventListener('pointerup', function (e) { up(k, e); });
  canvas.addEventListener('pointercancel', function () { state.drag = null; });
});

// ---- tool bar ----------------------------------------------------------------------------
const setSelect = document.getElementById('mask-set');
function fillSets() {
  setSelect.textContent = '';
  state.sets.forEach(function (s, n) {
    const o = document.createElement('option'); o.value = n; o.textContent = s.name; setSelect.appendChild(o); });
  setSelect.value = state.set;
}
fillSets();
setSelect.addEventListener('change', function () { state.set = Number(setSelect.value); drawAll(); });
document.getElementById('add-set').addEventListener('click', function () {
  const name = document.getElementById('new-set').value.trim();
  if (!/^[A-Za-z0-9_.-]+$/.test(name) || state.sets.some(function (s) { return s.name === name; })) {
    alert('A new mask set needs a new name of letters, digits, _ . -'); return; }
  state.sets.push({ name: name, dir: 'masks/' + name, masks: new Map(), existed: false });
  state.set = state.sets.length - 1; fillSets(); drawAll();
});
for (const input of document.querySelectorAll('input[name=tool]'))
  input.addEventListener('change', function () { if (input.checked) state.tool = input.value; });
const radius = document.getElementById('brush-radius');
radius.addEventListener('input', function () { const r = Number(radius.value); if (r > 0) state.radius = r; });
document.getElementById('show-masks').addEventListener('change', drawAll);
document.getElementById('show-lights').addEventListener('change', drawAll);

// ---- YAML writer: the tree of yaml_tree.h back to block YAML --------------------------------
function isScalar(n) { return n !== null && !Array.isArray(n) && !('m' in n); }
function isEmpty(n) { return Array.isArray(n) ? n.length === 0 : ('m' in n && n.m.length === 0); }
function scalarText(n) {
  if ('n' in n) return 'null';
  if ('p' in n) {
    const t = n.p;
    return t === '' || /[\n\r]/.test(t) || /^\s|\s$/.test(t) ? JSON.stringify(t) : t;
  }
  return JSON.stringify(n.q);
}
function flowSafe(n) {
  if (!isScalar(n)) return false;
  if (!('p' in n)) return true;
  const t = n.p;
  return /^[A-Za-z0-9_.\/+~-][A-Za-z0-9_.\/+~\-"' ]*$/.test(t) && !/ #|: |\s$|^-( |$)/.test(t);
}
// A short list of flow-safe scalars, or a short mapping of such scalars and lists, goes on one
// line, as `{image: a.png, circle: [4, 4, 3]}`.
function flowable(n, depth) {
  if (isScalar(n)) return flowSafe(n);
  if (isEmpty(n) || depth > 3) return false;
  if (Array.isArray(n)) return n.every(flowSafe);  // a list of mappings stays one item a line
  return n.m.every(function (kv) { return flowSafe(kv[0]) && flowable(kv[1], depth + 1); });
}
function canFlow(n) {
  return !isScalar(n) && !isEmpty(n) && flowable(n, 0) && flowText(n).length <= 90;
}
function flowText(n) {
  if (isScalar(n)) return scalarText(n);
  if (Array.isArray(n)) return '[' + n.map(flowText).join(', ') + ']';
  return '{' + n.m.map(function (kv) { return scalarText(kv[0]) + ': ' + flowText(kv[1]); }).join(', ') + '}';
}
function inline(n) {
  if (isScalar(n)) return scalarText(n);
  if (isEmpty(n)) return Array.isArray(n) ? '[]' : '{}';
  if (canFlow(n)) return flowText(n);
  return null;
}
function emitBlock(n, indent) {
  const pad = ' '.repeat(indent);
  let lines = [];
  if (Array.isArray(n)) {
    for (const item of n) {
      const one = inline(item);
      if (one !== null) { lines.push(pad + '- ' + one); continue; }
      const sub = emitBlock(item, indent + 2);
      sub[0] = pad + '- ' + sub[0].slice(indent + 2);
      lines = lines.concat(sub);
    }
  } else {
    for (const kv of n.m) lines = lines.concat(emitEntry(scalarText(kv[0]), kv[1], indent));
  }
  return lines;
}
function emitEntry(key, value, indent) {
  const one = inline(value), pad = ' '.repeat(indent);
  if (one !== null) return [pad + key + ': ' + one];
  return [pad + key + ':'].concat(emitBlock(value, indent + 2));
}
function plainOrQuoted(text) { return /^[A-Za-z0-9_.\/-]+$/.test(text) && !/^[-.]/.test(text) ? { p: text } : { q: text }; }
function num(x) { return { p: String(parseFloat(x.toFixed(4))) }; }
function keyOf(kv) { return 'p' in kv[0] ? kv[0].p : ('q' in kv[0] ? kv[0].q : ''); }
function lookup(map, key) {
  if (!map || !map.m) return undefined;
  const e = map.m.find(function (kv) { return keyOf(kv) === key; });
  return e ? e[1] : undefined;
}
// Sets key to value in mapping entries (value null: removes it); a new key goes after the
// last of `after` present, else at the end.
function setKey(map, key, value, after) {
  const at = map.m.findIndex(function (kv) { return keyOf(kv) === key; });
  if (value === null) { if (at >= 0) map.m.splice(at, 1); return; }
  if (at >= 0) { map.m[at][1] = value; return; }
  let pos = -1;
  for (const a of after) pos = Math.max(pos, map.m.findIndex(function (kv) { return keyOf(kv) === a; }));
  map.m.splice(pos >= 0 ? pos + 1 : map.m.length, 0, [{ p: key }, value]);
}
function lightTree(l, originals) {
  const orig = l.orig >= 0 && originals ? originals[l.orig] : undefined;
  if (orig && !l.changed) return orig;
  const m = { m: [] };
  if (orig && orig.m)  // keep what is not the position (its name, say)
    for (const kv of orig.m) if (['theta', 'phi', 'pixel', 'rect', 'ball_pixel'].indexOf(keyOf(kv)) < 0) m.m.push(kv);
  if (l.kind === 'direction') { m.m.push([{ p: 'theta' }, num(l.theta)]); m.m.push([{ p: 'phi' }, num(l.phi)]); }
  else if (l.kind === 'pixel') m.m.push([{ p: 'pixel' }, [{ p: String(l.x) }, { p: String(l.y) }]]);
  else if (l.kind === 'rect') m.m.push([{ p: 'rect' }, [l.x, l.y, l.w, l.h].map(function (x) { return { p: String(x) }; })]);
  return m;
}
function conditionsTree() {
  const original = lookup(D.tree, 'conditions');
  return original.map(function (item, k) {
    const c = JSON.parse(JSON.stringify(item)), s = state.conds[k];
    setKey(c, 'role', s.role === 'normal' ? null : { p: s.role }, ['id', 'description']);
    const lights = s.lights.map(function (l) { return lightTree(l, lookup(item, 'lights')); });
    setKey(c, 'lights', lights.length ? lights : null, []);
    return c;
  });
}
function maskSetsTree() {
  const original = lookup(D.tree, 'mask_sets');
  const out = { m: [] };
  for (const set of state.sets) {
    const written = lookup(original, set.name);
    const entries = { m: [] };
    set.masks.forEach(function (m, id) {
      if (!m.existed && !m.bits.some(function (b) { return b; })) return;  // never painted
      const path = written ? lookup(written, id) : undefined;
      entries.m.push([{ p: id }, path && isScalar(path) ? path : plainOrQuoted(m.path)]);
    });
    if (entries.m.length) out.m.push([plainOrQuoted(set.name), entries]);
  }
  return out.m.length ? out : null;
}
function manifestText() {
  let out = '';
  for (const seg of D.sections) {
    if (seg.text !== undefined) { out += seg.text; continue; }
    if (seg.section === 'conditions') out += emitEntry('conditions', conditionsTree(), 0).join('\n') + '\n';
    else if (seg.section === 'mask_sets') {
      const t = maskSetsTree();
      if (t) out += emitEntry('mask_sets', t, 0).join('\n') + '\n';
    } else {
      const root = JSON.parse(JSON.stringify(D.tree));
      setKey(root, 'conditions', conditionsTree(), []);
      setKey(root, 'mask_sets', maskSetsTree(), []);
      out += emitBlock(root, 0).join('\n') + '\n';
    }
  }
  return out;
}

// ---- PNG writer: 8-bit grey, stored deflate blocks ----------------------------------------
const CRC = (function () {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; ++n) { let c = n; for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1; t[n] = c >>> 0; }
  return t;
})();
function crc32(bytes) { let c = 0xffffffff; for (const b of bytes) c = CRC[(c ^ b) & 0xff] ^ (c >>> 8); return (c ^ 0xffffffff) >>> 0; }
function be32(x) { return [(x >>> 24) & 255, (x >>> 16) & 255, (x >>> 8) & 255, x & 255]; }
function chunk(type, body) {
  const head = Array.from(type, function (ch) { return ch.charCodeAt(0); }).concat(Array.from(body));
  return be32(body.length).concat(head, be32(crc32(head)));
}
function maskPng(bits) {
  const raw = new Uint8Array(H * (W + 1));
  for (let j = 0; j < H; ++j) for (let i = 0; i < W; ++i) raw[j * (W + 1) + 1 + i] = bits[j * W + i] ? 255 : 0;
  const z = [0x78, 0x01];
  for (let at = 0; at < raw.length || at === 0; at += 65535) {
    const n = Math.min(65535, raw.length - at), last = at + n >= raw.length ? 1 : 0;
    z.push(last, n & 255, n >> 8, ~n & 255, (~n >> 8) & 255);
    for (let q = 0; q < n; ++q) z.push(raw[at + q]);
    if (last) break;
  }
  let a = 1, b = 0;
  for (const x of raw) { a = (a + x) % 65521; b = (b + a) % 65521; }
  z.push.apply(z, be32(((b << 16) | a) >>> 0));
  const sig = [137, 80, 78, 71, 13, 10, 26, 10];
  const ihdr = be32(W).concat(be32(H), [8, 0, 0, 0, 0]);
  return new Uint8Array(sig.concat(chunk('IHDR', ihdr), chunk('IDAT', z), chunk('IEND', [])));
}

// ---- export ------------------------------------------------------------------------------
let urls = [];
function exportAll() {
  for (const u of urls) URL.revokeObjectURL(u);
  urls = [];
  const files = [];
  const text = manifestText();
  files.push({ path: D.file_name, blob: new Blob([text], { type: 'text/yaml' }) });
  for (const set of state.sets)
    set.masks.forEach(function (m) {
      if (!m.existed && !m.bits.some(function (b) { return b; })) return;
      files.push({ path: m.path, blob: new Blob([maskPng(m.bits)], { type: 'image/png' }) });
    });
  const ul = document.getElementById('downloads');
  ul.textContent = '';
  for (const f of files) {
    const url = URL.createObjectURL(f.blob); urls.push(url);
    const li = document.createElement('li'), a = document.createElement('a');
    a.href = url; a.download = f.path.split('/').pop(); a.dataset.path = f.path; a.textContent = f.path;
    li.appendChild(a); ul.appendChild(li);
  }
  const refs = state.conds.filter(function (c) { return c.role === 'reference'; }).length;
  document.getElementById('warnings').textContent = refs === 1 ? '' :
    'Exactly one condition must be the reference (now ' + refs + '): validate will refuse this manifest.';
  document.getElementById('exported-manifest').textContent = text;
  return text;
}
document.getElementById('export-button').addEventListener('click', exportAll);

window.relightEdit = { data: D, state: state, log: log, exportAll: exportAll, manifestText: manifestText, scale: S };
drawAll();
document.body.dataset.ready = '1';
})();
)JS";

}  // namespace relight::edit
