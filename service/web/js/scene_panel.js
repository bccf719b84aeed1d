// Step 1: meshes (uploaded or from an example), their placement, the workspace, pitch or
// cells, tool radius and connectivity; build through POST /scenes; the blocked cells on demand.

import { api, ApiError } from './api.js';
import { Lattice } from './grid.js';
import { readNpzArray } from './npz.js';
import { $, el, num, showError, clearErrors, setStatus } from './util.js';
import { meshObject, place } from './view.js';

const FORMATS = ['stl', 'obj', 'ply'];
const vec = (prefix) => ['x', 'y', 'z'].map((a) => Number($(`#${prefix}-${a}`).value));
// values within 1e-9 of zero (CAD exports' -9e-13) show as 0
const setVec = (prefix, v) => ['x', 'y', 'z'].forEach((a, k) => {
  $(`#${prefix}-${a}`).value = String(Math.abs(v[k]) < 1e-9 ? 0 : num(v[k], 6));
});

// One byte per cell (1 = free) from the grid's stored `obs`: the format antpath-grid/2 stores
// it bit-packed (numpy packbits, most significant bit first); /1 stored one byte per cell.
export function occupancy(stored, cells) {
  if (stored.length === cells) return stored;
  const out = new Uint8Array(cells);
  for (let i = 0; i < cells; i++) out[i] = (stored[i >> 3] >> (7 - (i & 7))) & 1;
  return out;
}

// a multiple of `step` at or below (floor) / above (ceil) x, written without float noise
const snap = (x, step, up) => {
  const k = (up ? Math.ceil : Math.floor)(x / step + (up ? -1e-9 : 1e-9));
  return Number((k * step).toPrecision(12));
};

export class ScenePanel {
  constructor(view, { onBuilt, onChanged, onExample }) {
    this.view = view;
    this.onBuilt = onBuilt;
    this.onChanged = onChanged;
    this.onExample = onExample;  // (example {name, file, targets|points, mode, ...}, lattice)
    this.examples = [];
    this.meshes = [];          // {key, id, filename, format, data, object, position, rotation_deg, scale}
    this.primitives = [];      // box / sphere / cylinder / points obstacles of an example or recording
    this.toolBox = null;       // a box tool from a document (the form edits sphere tools)
    this.built = null;         // SceneOut of the last build
    this.builtDoc = null;      // JSON of the document it was built from
    this.lattice = null;
    this.robots = [];          // GET /robots items
    this.robotDoc = null;      // the robot entry of a loaded document (what the form does not edit)
    this.robotsReady = api.listRobots().then((list) => list.items.forEach((r) => this._robotOption(r))).catch(() => {});
    this.wsEdited = false;
    this.uploading = null;
    this._key = 0;
    this._wire();
    this.refreshView();
  }

  _wire() {
    $('#upload-input').addEventListener('change', (e) => this.upload([...e.target.files]).finally(() => { e.target.value = ''; }));
    $('#example-select').addEventListener('change', (e) => e.target.value && this.loadExample(e.target.value));
    $('#build-scene').addEventListener('click', () => this.build().catch(() => {}));
    $('#fit-workspace').addEventListener('click', () => this.fitWorkspace());
    $('#show-blocked').addEventListener('change', () => this.showBlocked());
    $('#show-robot-blocked').addEventListener('change', () => this.showRobotBlocked());
    $('#robot-upload').addEventListener('change', (e) => {
      const f = e.target.files[0];
      if (f) this.uploadRobot(f).finally(() => { e.target.value = ''; });
    });
    for (const id of ['robot-select', 'robot-base-x', 'robot-base-y', 'robot-base-z', 'robot-base-rz', 'robot-tcp-z', 'robot-spin']) {
      $(`#${id}`).addEventListener('input', () => this.changed());
    }
    for (const id of ['ws-min-x', 'ws-min-y', 'ws-min-z', 'ws-max-x', 'ws-max-y', 'ws-max-z']) {
      $(`#${id}`).addEventListener('input', () => { this.wsEdited = true; this.changed(); });
    }
    for (const id of ['pitch-input', 'cells-input', 'tool-radius-input', 'connectivity-select']) {
      $(`#${id}`).addEventListener('input', () => this.changed());
    }
    $('#pitch-input').addEventListener('input', () => { $('#cells-input').value = ''; });
    $('#cells-input').addEventListener('input', () => { if ($('#cells-input').value.trim()) $('#pitch-input').value = ''; });
    api.examples().then((list) => {
      this.examples = list;
      for (const ex of list) $('#example-select').append(el('option', { value: ex.file, text: ex.name }));
    }).catch(() => {});
  }

  // the working plane at mid-height when it is outside the workspace
  keepPlaneInside() {
    const lo = vec('ws-min')[2], hi = vec('ws-max')[2], z = Number($('#plane-z').value);
    if (!(z >= lo && z <= hi) && hi > lo) {
      $('#plane-z').value = String(num((lo + hi) / 2, 4));
      this.view.setPlane(Number($('#plane-z').value));
    }
  }

  changed() {
    clearErrors('workspace', 'pitch', 'cells', 'tool', 'scene', 'file');
    this.keepPlaneInside();
    this.refreshView();
    this.onChanged?.();
  }

  get toolRadius() { const r = Number($('#tool-radius-input').value); return Number.isFinite(r) && r > 0 ? r : 0; }

  // the scene document of the form (meshes by id)
  document() {
    const doc = { workspace: { min: vec('ws-min'), max: vec('ws-max') },
      connectivity: $('#connectivity-select').value, obstacles: [] };
    const cells = $('#cells-input').value.trim();
    if (cells) doc.cells = cells.split(/[\s,x×]+/).filter(Boolean).map(Number);
    else doc.pitch = Number($('#pitch-input').value);
    const r = $('#tool-radius-input').value.trim();
    if (this.toolBox && r === '') doc.tool = { box: this.toolBox };
    else if (r !== '') doc.tool = { sphere: Number(r) };
    for (const m of this.meshes) {
      doc.obstacles.push({ mesh_id: m.id, position: m.position, rotation_deg: m.rotation_deg, scale: m.scale });
    }
    doc.obstacles.push(...this.primitives);
    const robot = this.robotEntry();
    if (robot) doc.robot = robot;
    return doc;
  }

  // the scene's robot entry from the form (and what a loaded document said beyond it)
  robotEntry() {
    const id = $('#robot-select').value;
    if (!id) return null;
    const known = this.robots.find((r) => r.id === id);
    const prev = this.robotDoc || {};
    const baseRot = [...(prev.base?.rotation_deg || [0, 0, 0])];
    baseRot[2] = Number($('#robot-base-rz').value) || 0;
    const tcp = { position: [...(prev.tcp?.position || [0, 0, 0])], rotation_deg: prev.tcp?.rotation_deg || [0, 0, 0] };
    tcp.position[2] = Number($('#robot-tcp-z').value) || 0;
    const orientation = { ...(prev.orientation || { rotation_deg: [180, 0, 0] }), spin: $('#robot-spin').checked ? 'free' : 'fixed' };
    const out = { [known && known.kind === 'uploaded' ? 'robot_id' : 'model']: id,
      base: { position: vec('robot-base'), rotation_deg: baseRot }, tcp, orientation };
    for (const k of ['tool_mesh', 'tcp_speed']) if (prev[k] !== undefined) out[k] = prev[k];
    return out;
  }

  _robotOption(r) {
    if (this.robots.some((x) => x.id === r.id)) return;
    this.robots.push(r);
    $('#robot-select').append(el('option', { value: r.id,
      text: r.kind === 'builtin' ? `${r.name} (${r.id})` : `${r.name} (uploaded ${r.id.slice(0, 8)})` }));
  }

  // POST /robots: validated and stored once by content; then selected
  async uploadRobot(file) {
    clearErrors('robot');
    setStatus(`uploading ${file.name}…`, true);
    try {
      const r = await api.uploadRobot(file.name, await file.arrayBuffer());
      this._robotOption(r);
      $('#robot-select').value = r.id;
      this.changed();
      setStatus(`robot ${r.name} stored`);
      document.body.dataset.robotUploaded = r.id;
    } catch (exc) {
      showError('robot', `${file.name}: ${exc.detail || exc.message}`, 'robot');
      setStatus('');
    }
  }

  async setRobotForm(robot) {
    await this.robotsReady;
    this.robotDoc = robot || null;
    const id = robot ? (robot.model || robot.robot_id || '') : '';
    if (id && ![...$('#robot-select').options].some((o) => o.value === id)) {
      $('#robot-select').append(el('option', { value: id, text: id }));
    }
    $('#robot-select').value = id;
    if (!robot) return;
    setVec('robot-base', robot.base?.position || [0, 0, 0]);
    $('#robot-base-rz').value = String((robot.base?.rotation_deg || [0, 0, 0])[2]);
    $('#robot-tcp-z').value = String((robot.tcp?.position || [0, 0, 0])[2]);
    $('#robot-spin').checked = (robot.orientation?.spin || 'fixed') === 'free';
  }

  get dirty() { return !this.built || JSON.stringify(this.document()) !== this.builtDoc; }

  async addMesh(filename, data, { id = null, position = [0, 0, 0], rotation_deg = [0, 0, 0], scale = 1 } = {}) {
    const format = filename.split('.').pop().toLowerCase();
    if (!FORMATS.includes(format)) throw new ApiError({ status: 422, field: 'filename', detail: `unsupported mesh type ${format}: .stl, .obj or .ply` });
    if (!id) id = (await api.uploadMesh(filename, data)).id;
    return this._push(filename, format, data, { id, position, rotation_deg, scale });
  }

  _push(filename, format, data, { id, position = [0, 0, 0], rotation_deg = [0, 0, 0], scale = 1 }) {
    const object = meshObject(format, data);
    const m = { key: ++this._key, id, filename, format, data, object, position, rotation_deg, scale };
    place(object, m);
    this.meshes.push(m);
    return m;
  }

  // the user's files: drawn as soon as they are parsed here, while POST /meshes validates and
  // stores them; the server's verdict decides (a rejected file is taken out again)
  upload(files) {
    this.uploading = this._upload(files).finally(() => { this.uploading = null; });
    return this.uploading;
  }

  async _upload(files) {
    clearErrors('file');
    const errors = [];
    for (const f of files) {
      const format = f.name.split('.').pop().toLowerCase();
      const data = await f.arrayBuffer();
      setStatus(`uploading ${f.name}…`, true);
      const stored = api.uploadMesh(f.name, data);
      let m = null;
      if (FORMATS.includes(format)) {
        try {
          m = this._push(f.name, format, data, { id: null });
          this.renderMeshTable();
          if (this.meshes.length === 1 && !this.wsEdited) this.fitWorkspace();
          else this.changed();
        } catch { m = null; }    // not parseable here: the server's detail says why
      }
      try {
        const info = await stored;
        if (m) m.id = info.id; else this._push(f.name, format, data, { id: info.id });
      } catch (exc) {
        if (m) this.meshes = this.meshes.filter((x) => x !== m);
        const detail = exc.detail || exc.message;
        errors.push(detail.includes(f.name) ? detail : `${f.name}: ${detail}`);
      }
    }
    setStatus('');
    this.renderMeshTable();
    this.changed();
    if (errors.length) showError('file', errors.join('\n'), 'file');
  }

  async loadExample(url) {
    setStatus('loading example…', true);
    clearErrors();
    try {
      const doc = await api.exampleDoc(url);
      const base = url.slice(0, url.lastIndexOf('/') + 1);
      this.reset();
      for (const ob of doc.obstacles || []) {
        if (ob.mesh) {
          const data = await api.exampleFile(base + ob.mesh);
          await this.addMesh(ob.mesh.split('/').pop(), data, ob);
        } else {
          this.primitives.push(ob);
        }
      }
      this.setForm(doc);
      await this.setRobotForm(doc.robot);
      this.renderMeshTable();
      this.changed();
      this.view.fit();
      // the demo's targets (and request) for this scene, as `antpath demo` plans it
      const meta = this.examples.find((ex) => ex.file === url);
      if (meta) this.onExample?.(meta, this.formLattice());
      setStatus('example loaded: build the scene');
    } catch (exc) {
      showError(exc.field, exc.detail || exc.message, 'scene');
      setStatus('');
    }
  }

  // a recorded scene (canonical document) with its meshes from the recording's attachments
  async loadRecorded(doc, attachments) {
    this.reset();
    $('#example-select').value = '';   // the recording's scene, not the example's
    const obs = doc.obstacles || [];
    for (let i = 0; i < obs.length; i++) {
      const ob = obs[i];
      if (ob.mesh !== undefined || ob.mesh_id !== undefined) {
        const att = attachments[i];
        if (!att) continue;
        // upload the recorded bytes (stored once by sha256) so the scene can be built here
        await this.addMesh(att.name, att.data, { ...ob, id: null });
      } else {
        this.primitives.push(ob);
      }
    }
    this.setForm(doc);
    // a URDF robot of a recording names a file this server cannot read: the tool alone here
    await this.setRobotForm(doc.robot && !doc.robot.urdf ? doc.robot : null);
    this.renderMeshTable();
    this.changed();
  }

  reset() {
    this.meshes = [];
    this.primitives = [];
    this.toolBox = null;
    this.built = null;
    this.lattice = null;
    $('#show-blocked').checked = false;
    this.view.setBlocked(null, 0);
    $('#show-robot-blocked').checked = false;
    this.view.setRobotBlocked(null, null);
    // a path belongs to the scene it was planned in
    this.view.setPaths(null, null);
    $('#plan-result').hidden = true;
    $('#scene-info').textContent = '';
    delete document.body.dataset.planId;
    delete document.body.dataset.sceneId;
  }

  setForm(doc) {
    setVec('ws-min', doc.workspace.min);
    setVec('ws-max', doc.workspace.max);
    this.wsEdited = true;
    $('#pitch-input').value = doc.pitch !== undefined ? String(doc.pitch) : '';
    $('#cells-input').value = doc.cells ? doc.cells.join(' ') : '';
    const tool = doc.tool || {};
    $('#tool-radius-input').value = tool.sphere !== undefined ? String(tool.sphere) : '';
    this.toolBox = tool.box || null;
    $('#connectivity-select').value = doc.connectivity || '26';
    this.view.setUnits(doc.units || '');
    const [lo, hi] = [doc.workspace.min[2], doc.workspace.max[2]];
    $('#plane-z').value = String(num((lo + hi) / 2, 4));
    this.view.setPlane(Number($('#plane-z').value));
  }

  renderMeshTable() {
    const list = $('#mesh-list');
    list.replaceChildren();
    for (const m of this.meshes) {
      m.position = [...m.position];
      m.rotation_deg = [...m.rotation_deg];
      const edit = () => { place(m.object, m); this.changed(); };
      const v3 = (label, key) => [el('span', { text: label }), ...[0, 1, 2].map((k) => el('input', {
        type: 'number', step: 'any', value: String(m[key][k]), 'aria-label': `${m.filename} ${key} ${'xyz'[k]}`,
        oninput: (e) => { m[key][k] = Number(e.target.value) || 0; edit(); } }))];
      list.append(el('div', { class: 'mesh-item', 'data-testid': 'mesh-row', 'data-mesh': m.id },
        el('div', { class: 'mesh-head' },
          el('b', { text: m.filename, title: m.id }),
          el('span', { class: 'note', text: `${m.object.userData.triangles.toLocaleString()} triangles` }),
          el('button', { type: 'button', class: 'icon', title: 'remove', text: '×',
            onclick: () => { this.meshes = this.meshes.filter((x) => x !== m); this.renderMeshTable(); this.changed(); } })),
        el('div', { class: 'vec' }, ...v3('pos', 'position')),
        el('div', { class: 'vec' }, ...v3('rot°', 'rotation_deg')),
        el('div', { class: 'vec' }, el('span', { text: 'scale' }), el('input', {
          type: 'number', step: 'any', min: '0', value: String(Array.isArray(m.scale) ? m.scale[0] : m.scale),
          'aria-label': `${m.filename} scale`,
          oninput: (e) => { m.scale = Number(e.target.value) || 1; edit(); } }))));
    }
    const prim = this.primitives.map((o) => Object.keys(o)[0]);
    $('#primitive-list').textContent = prim.length ? `+ ${prim.length} primitive obstacle(s): ${prim.join(', ')}` : '';
  }

  // the lattice of the form as it stands (the built scene's once built): cells given, or
  // max(1, round(extent / pitch)) per axis as geometry.scene does; null when incomplete
  formLattice() {
    if (this.built && !this.dirty && this.lattice) return this.lattice;
    const lo = vec('ws-min'), hi = vec('ws-max');
    let cells = $('#cells-input').value.trim().split(/[\s,x×]+/).filter(Boolean).map(Number);
    if (cells.length !== 3) {
      const pitch = Number($('#pitch-input').value);
      if (!(pitch > 0)) return null;
      cells = [0, 1, 2].map((k) => Math.max(1, Math.round((hi[k] - lo[k]) / pitch)));
    }
    if (!cells.every((c) => Number.isInteger(c) && c > 0) || !lo.every((v, k) => hi[k] > v)) return null;
    if (cells[0] * cells[1] * cells[2] > 2e8) return null;
    return new Lattice({ cells_xyz: cells, workspace: { min: lo, max: hi } });
  }

  refreshView() {
    this.view.setMeshes(this.meshes.map((m) => m.object));
    // point obstacles are drawn on the lattice's cells: visible before any build
    this.view.setPrimitives(this.primitives, this.primitives.some((o) => o.points !== undefined)
      ? this.formLattice() : null);
    this.view.setWorkspace(vec('ws-min'), vec('ws-max'));
  }

  // the workspace box around the placed meshes, with a margin, rounded outwards to whole
  // cells of the pitch the user typed (kept as typed); without a pitch, one that gives about
  // 50 cells along the longest side
  fitWorkspace() {
    if (!this.meshes.length) return;
    this.view.setMeshes(this.meshes.map((m) => m.object));
    const box = this.view.bounds().makeEmpty();
    for (const m of this.meshes) box.expandByObject(m.object);
    const size = box.getSize(box.min.clone());
    const margin = Math.max(size.x, size.y, size.z) * 0.15 + this.toolRadius;
    let pitch = Number($('#pitch-input').value);
    if (!(pitch > 0)) {
      pitch = Number(((Math.max(size.x, size.y, size.z) + 2 * margin) / 50).toPrecision(2));
      $('#pitch-input').value = String(pitch);
    }
    $('#cells-input').value = '';
    // no margin below: meshes usually stand on the floor, and the tool does not go under it
    const lo = [box.min.x - margin, box.min.y - margin, box.min.z];
    const hi = [box.max.x + margin, box.max.y + margin, box.max.z + margin];
    const put = (prefix, v) => ['x', 'y', 'z'].forEach((a, k) => { $(`#${prefix}-${a}`).value = String(v[k]); });
    put('ws-min', lo.map((v) => snap(v, pitch, false)));
    put('ws-max', hi.map((v) => snap(v, pitch, true)));
    this.changed();
    this.view.fit();
  }

  async build() {
    if (this.uploading) await this.uploading;
    clearErrors('workspace', 'pitch', 'cells', 'tool', 'scene', 'file');
    const doc = this.document();
    setStatus('building the grid…', true);
    $('#build-scene').disabled = true;
    try {
      const scene = await api.createScene(doc);
      this.built = scene;
      this.builtDoc = JSON.stringify(doc);
      const g = scene.grid;
      $('#scene-info').textContent = `scene ${scene.id.slice(0, 12)}: ${scene.cells_xyz.join(' × ')} cells, ` +
        `${g.free.toLocaleString()} free, ${g.blocked.toLocaleString()} blocked, ${g.edges.toLocaleString()} moves; ` +
        `pitch ${scene.pitch.map((p) => num(p, 4)).join(' / ')}`;
      document.body.dataset.sceneId = scene.id;
      this.lattice = new Lattice(scene);
      setStatus('loading the occupancy…', true);
      const obs = await readNpzArray((range) => api.gridRange(scene.id, range), 'obs');
      this.lattice = new Lattice(scene, occupancy(obs.data, scene.grid.cells));
      this.refreshView();
      this.showBlocked();
      $('#robot-blocked-label').hidden = !doc.robot;
      $('#show-robot-blocked').checked = false;
      this.showRobotBlocked();
      setStatus('scene built');
      this.onBuilt?.(scene);
      return scene;
    } catch (exc) {
      const field = exc.field || '';
      showError(field.startsWith('obstacles') ? 'file' : field, exc.detail || exc.message, 'scene');
      setStatus('build failed');
      throw exc;
    } finally {
      $('#build-scene').disabled = false;
    }
  }

  // the free cells the arm cannot serve, coloured by reason (GET /scenes/{id}/robot-points)
  async showRobotBlocked() {
    const on = $('#show-robot-blocked').checked && this.built && this.lattice;
    $('#robot-legend').hidden = !on;
    if (!on) { this.view.setRobotBlocked(null, null); return; }
    const sceneId = this.built.id;
    setStatus('checking every free cell for the arm…', true);
    try {
      const doc = await api.robotPoints(sceneId);
      if (!this.built || this.built.id !== sceneId || !$('#show-robot-blocked').checked) return;
      this.view.setRobotBlocked(doc.points, this.lattice);
      $('#robot-blocked-counts').textContent = `(${Object.entries(doc.counts).filter(([k]) => k !== 'ok')
        .map(([k, n]) => `${k} ${n.toLocaleString()}`).join(', ')}; ${doc.counts.ok.toLocaleString()} served)`;
      document.body.dataset.robotPoints = sceneId;
      setStatus('arm movement points shown');
    } catch (exc) {
      showError('robot', exc.detail || exc.message, 'scene');
      setStatus('');
    }
  }

  showBlocked() {
    const on = $('#show-blocked').checked && this.lattice && this.lattice.obs;
    this.view.setBlocked(on ? this.lattice.blockedCentres() : null, on ? Math.min(...this.lattice.pitch) : 0);
  }
}
