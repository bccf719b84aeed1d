// The 3D view: obstacles, workspace box, working plane, blocked cells, targets and paths.
// Z is up (the scene documents' convention). Renders on demand (no animation loop), so an
// idle page costs nothing; OrbitControls give orbit (left), pan (right) and zoom (wheel).

import * as THREE from '../vendor/three/three.module.js';
import { OrbitControls } from '../vendor/three/OrbitControls.js';
import { STLLoader } from '../vendor/three/STLLoader.js';
import { OBJLoader } from '../vendor/three/OBJLoader.js';
import { PLYLoader } from '../vendor/three/PLYLoader.js';

const COLORS = { mesh: 0x8a94a6, primitive: 0x9aa5b8, workspace: 0x475467, plane: 0x1f6feb,
  blocked: 0xb42318, target: 0x0f172a, smooth: 0xe11d48, grid: 0x2563eb, minclear: 0xf59e0b,
  points: 0x1d2433 };
// robot-blocked cells by reason (geometry.robot.arm.POINT_REASONS), as the legend says
export const REASON_COLORS = { unreachable: 0x7c3aed, 'joint-limit': 0x0891b2, singular: 0xdb2777,
  'arm-collision': 0xea580c };
// the axis triad in the lower left corner (CSS pixels) and its arrows' colours: x, y, z
const TRIAD_PX = 96;
const AXES = [['x', [1, 0, 0], 0xd62728], ['y', [0, 1, 0], 0x2ca02c], ['z', [0, 0, 1], 0x1f5fd6]];
// the scale bar aims at about this many pixels (then rounds to 1, 2 or 5 x 10^k units)
const SCALE_PX = 110;

// point numbers of a `points` obstacle: a list, or {from, to} inclusive (1-based)
export function pointNumbers(spec) {
  if (Array.isArray(spec)) return spec.map(Number);
  if (spec && Number.isFinite(spec.from) && Number.isFinite(spec.to)) {
    const out = [];
    for (let p = spec.from; p <= spec.to && out.length < 1_000_000; p++) out.push(p);
    return out;
  }
  return [];
}

// an arrow of the triad: a shaft and a cone along `dir`, unlit (one flat colour)
function triadArrow(dir, color) {
  const material = new THREE.MeshBasicMaterial({ color });
  const shaft = new THREE.Mesh(new THREE.CylinderGeometry(0.055, 0.055, 0.72, 12), material);
  shaft.position.y = 0.36;
  const head = new THREE.Mesh(new THREE.ConeGeometry(0.15, 0.3, 16), material);
  head.position.y = 0.87;
  const arrow = new THREE.Group();
  arrow.add(shaft, head);
  arrow.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), new THREE.Vector3(...dir));
  return arrow;
}

// an Object3D of a mesh file (STL, OBJ or PLY bytes)
export function meshObject(format, data) {
  let obj;
  if (format === 'stl') obj = new THREE.Mesh(new STLLoader().parse(data));
  else if (format === 'ply') obj = new THREE.Mesh(new PLYLoader().parse(data));
  else obj = new OBJLoader().parse(new TextDecoder().decode(data));
  const material = new THREE.MeshLambertMaterial({ color: COLORS.mesh, side: THREE.DoubleSide });
  let triangles = 0;
  obj.traverse((o) => {
    if (!o.isMesh) return;
    o.material = material;
    if (!o.geometry.attributes.normal) o.geometry.computeVertexNormals();
    const g = o.geometry;
    triangles += (g.index ? g.index.count : g.attributes.position.count) / 3;
  });
  const holder = new THREE.Group();
  holder.add(obj);
  holder.userData.triangles = triangles;
  return holder;
}

// T(position) Rz Ry Rx S(scale), as geometry.scene places a mesh
export function place(obj, { position = [0, 0, 0], rotation_deg = [0, 0, 0], scale = 1 }) {
  const s = Array.isArray(scale) ? scale : [scale, scale, scale];
  const r = rotation_deg.map(THREE.MathUtils.degToRad);
  obj.position.set(...position);
  obj.rotation.set(r[0], r[1], r[2], 'ZYX');
  obj.scale.set(...s);
  obj.updateMatrixWorld(true);
}

function primitiveObject(ob) {
  const material = new THREE.MeshLambertMaterial({ color: COLORS.primitive, transparent: true, opacity: 0.85 });
  if (ob.box) {
    const [a, b] = [ob.box.min, ob.box.max];
    const m = new THREE.Mesh(new THREE.BoxGeometry(b[0] - a[0], b[1] - a[1], b[2] - a[2]), material);
    m.position.set((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2);
    return m;
  }
  if (ob.sphere) {
    const m = new THREE.Mesh(new THREE.SphereGeometry(ob.sphere.radius, 32, 16), material);
    m.position.set(...ob.sphere.center);
    return m;
  }
  if (ob.cylinder) {
    const c = ob.cylinder;
    const m = new THREE.Mesh(new THREE.CylinderGeometry(c.radius, c.radius, c.height, 32), material);
    // three's cylinder runs along Y
    if ((c.axis || 'z') === 'z') m.rotation.x = Math.PI / 2;
    else if (c.axis === 'x') m.rotation.z = Math.PI / 2;
    m.position.set(...c.center);
    return m;
  }
  return null;   // points obstacles: drawn by View.setPrimitives on the lattice's cells
}

// cylinders along a polyline (WebGL lines are one pixel wide)
function tube(points, radius, color) {
  const group = new THREE.Group();
  const material = new THREE.MeshLambertMaterial({ color });
  const segs = points.length - 1;
  if (segs < 1) return group;
  const cyl = new THREE.InstancedMesh(new THREE.CylinderGeometry(radius, radius, 1, 10, 1, true), material, segs);
  const joints = new THREE.InstancedMesh(new THREE.SphereGeometry(radius, 10, 6), material, points.length);
  const up = new THREE.Vector3(0, 1, 0), m = new THREE.Matrix4(), q = new THREE.Quaternion();
  for (let i = 0; i < segs; i++) {
    const a = new THREE.Vector3(...points[i]), b = new THREE.Vector3(...points[i + 1]);
    const d = b.clone().sub(a), len = d.length();
    q.setFromUnitVectors(up, len > 0 ? d.clone().normalize() : up);
    m.compose(a.clone().add(b).multiplyScalar(0.5), q, new THREE.Vector3(1, Math.max(len, 1e-9), 1));
    cyl.setMatrixAt(i, m);
  }
  points.forEach((p, i) => joints.setMatrixAt(i, m.makeTranslation(p[0], p[1], p[2])));
  group.add(cyl, joints);
  return group;
}

// Software WebGL (SwiftShader, llvmpipe: no GPU) pays 2-3x per frame for multisampling;
// there the view renders without it, so a 100k-triangle scene still orbits.
function softwareGL() {
  const gl = document.createElement('canvas').getContext('webgl2');
  if (!gl) return false;
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|software/i.test(name);
}

export class View {
  constructor(container, labels) {
    this.container = container;
    this.labelsEl = labels;
    this.renderer = new THREE.WebGLRenderer({ antialias: !softwareGL(), preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(0xe9edf2);
    container.prepend(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.001, 1000);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(1.2, -1.6, 1.1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.render());
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667085, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(0.6, -0.8, 1.5);
    this.scene.add(sun);
    this.layers = {};
    for (const k of ['meshes', 'primitives', 'workspace', 'plane', 'blocked', 'robotBlocked', 'targets', 'paths', 'robot']) {
      this.layers[k] = new THREE.Group();
      this.scene.add(this.layers[k]);
    }
    this.labels = [];        // [{pos: Vector3, el}]
    this.units = '';         // the scene's length unit when it states one ("m", "mm")
    this.pointCount = 0;
    this._triad();
    this._scaleBar();
    this.marker = 0.01;
    this.planeZ = 0;
    this.renders = 0;
    this.onPick = null;
    this._pending = false;
    new ResizeObserver(() => this.resize()).observe(container);
    this._pickHandlers();
    this.resize();
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth), h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render() {
    if (this._pending) return;
    this._pending = true;
    requestAnimationFrame(() => {
      this._pending = false;
      this.renderer.render(this.scene, this.camera);
      this._renderTriad();
      this._updateScaleBar();
      this.renders++;
      this._placeLabels();
      document.body.dataset.renders = String(this.renders);
      this.container.dispatchEvent(new CustomEvent('rendered'));
    });
  }

  _clear(layer) {
    const g = this.layers[layer];
    g.traverse((o) => { if (o.geometry) o.geometry.dispose(); });
    g.clear();
  }

  // meshes: [{key, object}] where object came from meshObject() and is placed
  setMeshes(objects) {
    this.layers.meshes.clear();
    for (const o of objects) this.layers.meshes.add(o);
    this.render();
  }

  // obstacles: the scene document's box / sphere / cylinder / points entries; lattice (a
  // grid.js Lattice of the form or of the built scene) places the point obstacles' cells
  setPrimitives(obstacles, lattice = null) {
    this._clear('primitives');
    const points = [];
    for (const ob of obstacles) {
      if (ob.points !== undefined) { points.push(...pointNumbers(ob.points)); continue; }
      const o = primitiveObject(ob);
      if (o) this.layers.primitives.add(o);
    }
    const n = lattice ? points.filter((p) => p >= 1 && p <= lattice.n).length : 0;
    this.pointCount = n;
    if (n) {
      // dark cubes on the blocked movement points (the paper's Figure 7 draws them black)
      const size = Math.min(...lattice.pitch) * 0.5;
      const cubes = new THREE.InstancedMesh(new THREE.BoxGeometry(size, size, size),
        new THREE.MeshLambertMaterial({ color: COLORS.points }), n);
      const m = new THREE.Matrix4();
      let i = 0;
      for (const p of points) {
        if (p < 1 || p > lattice.n) continue;
        const c = lattice.point(p);
        cubes.setMatrixAt(i++, m.makeTranslation(c[0], c[1], c[2]));
      }
      this.layers.primitives.add(cubes);
    }
    this.render();
  }

  // how many point obstacles are drawn (for automation and the tests)
  pointObstacles() { return this.pointCount; }

  setUnits(units) { this.units = units || ''; this.render(); }

  // scene units per screen pixel at the orbit centre (what the scale bar measures)
  unitsPerPixel() {
    const dist = this.camera.position.distanceTo(this.controls.target);
    const h = Math.max(1, this.container.clientHeight);
    return (2 * dist * Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2))) / h;
  }

  _triad() {
    this.triadScene = new THREE.Scene();
    this.triadCamera = new THREE.PerspectiveCamera(40, 1, 0.1, 20);
    this.triadEl = document.createElement('div');
    this.triadEl.id = 'axis-triad';
    this.triadEl.style.width = `${TRIAD_PX}px`;
    this.triadEl.style.height = `${TRIAD_PX}px`;
    this.triadTips = [];
    for (const [name, dir, color] of AXES) {
      this.triadScene.add(triadArrow(dir, color));
      const label = document.createElement('span');
      label.className = `axis axis-${name}`;
      label.textContent = name;
      this.triadEl.append(label);
      this.triadTips.push([new THREE.Vector3(...dir).multiplyScalar(1.22), label]);
    }
    this.container.append(this.triadEl);
  }

  // the triad seen from the main camera's direction, in the lower left corner
  _renderTriad() {
    const r = this.renderer, w = this.container.clientWidth, h = this.container.clientHeight;
    const dir = this.camera.position.clone().sub(this.controls.target);
    if (dir.lengthSq() === 0) return;
    this.triadCamera.position.copy(dir.normalize().multiplyScalar(3.6));
    this.triadCamera.up.copy(this.camera.up);
    this.triadCamera.lookAt(0, 0, 0);
    r.autoClear = false;
    r.setScissorTest(true);
    r.setViewport(0, 0, TRIAD_PX, TRIAD_PX);
    r.setScissor(0, 0, TRIAD_PX, TRIAD_PX);
    r.clearDepth();
    r.render(this.triadScene, this.triadCamera);
    r.setScissorTest(false);
    r.setViewport(0, 0, w, h);
    r.autoClear = true;
    const v = new THREE.Vector3();
    for (const [tip, label] of this.triadTips) {
      v.copy(tip).project(this.triadCamera);
      label.style.left = `${((v.x + 1) / 2) * TRIAD_PX}px`;
      label.style.top = `${((1 - v.y) / 2) * TRIAD_PX}px`;
    }
  }

  _scaleBar() {
    this.scaleEl = document.createElement('div');
    this.scaleEl.id = 'scale-bar';
    this.scaleBarEl = document.createElement('div');
    this.scaleBarEl.className = 'bar';
    this.scaleLabelEl = document.createElement('span');
    this.scaleLabelEl.className = 'label';
    this.scaleEl.title = 'scale at the orbit centre (scene units)';
    this.scaleEl.append(this.scaleBarEl, this.scaleLabelEl);
    this.container.append(this.scaleEl);
  }

  // a round length (1, 2 or 5 x 10^k) near SCALE_PX pixels at the orbit centre's depth
  _updateScaleBar() {
    const perPx = this.unitsPerPixel();
    if (!(perPx > 0) || !Number.isFinite(perPx)) return;
    const raw = SCALE_PX * perPx, exp = 10 ** Math.floor(Math.log10(raw)), m = raw / exp;
    const length = (m >= 5 ? 5 : m >= 2 ? 2 : 1) * exp;
    this.scaleBarEl.style.width = `${length / perPx}px`;
    this.scaleLabelEl.textContent = `${Number(length.toPrecision(3))}${this.units ? ` ${this.units}` : ''}`;
  }

  setWorkspace(min, max) {
    this._clear('workspace');
    const box = new THREE.Box3(new THREE.Vector3(...min), new THREE.Vector3(...max));
    if (box.isEmpty()) return this.render();
    this.layers.workspace.add(new THREE.Box3Helper(box, COLORS.workspace));
    this.workspace = box;
    const size = box.getSize(new THREE.Vector3());
    this.marker = Math.max(size.length() * 0.008, 1e-6);
    this.setPlane(this.planeZ);
  }

  setPlane(z) {
    this.planeZ = z;
    this._clear('plane');
    if (!this.workspace) return this.render();
    const size = this.workspace.getSize(new THREE.Vector3()), c = this.workspace.getCenter(new THREE.Vector3());
    const plane = new THREE.Mesh(new THREE.PlaneGeometry(size.x, size.y),
      new THREE.MeshBasicMaterial({ color: COLORS.plane, transparent: true, opacity: 0.07, side: THREE.DoubleSide, depthWrite: false }));
    plane.position.set(c.x, c.y, z);
    const edge = new THREE.LineSegments(new THREE.EdgesGeometry(plane.geometry),
      new THREE.LineBasicMaterial({ color: COLORS.plane, transparent: true, opacity: 0.5 }));
    edge.position.copy(plane.position);
    this.layers.plane.add(plane, edge);
    this.render();
  }

  // blocked cells: small cubes up to 100k cells, square points beyond (cheap at millions)
  setBlocked(centres, pitch) {
    this._clear('blocked');
    const n = centres ? centres.length / 3 : 0;
    if (n && n <= 100_000) {
      const cubes = new THREE.InstancedMesh(new THREE.BoxGeometry(pitch * 0.7, pitch * 0.7, pitch * 0.7),
        new THREE.MeshLambertMaterial({ color: COLORS.blocked, transparent: true, opacity: 0.6 }), n);
      const m = new THREE.Matrix4();
      for (let i = 0; i < n; i++) cubes.setMatrixAt(i, m.makeTranslation(centres[3 * i], centres[3 * i + 1], centres[3 * i + 2]));
      this.layers.blocked.add(cubes);
    } else if (n) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(centres, 3));
      this.layers.blocked.add(new THREE.Points(g, new THREE.PointsMaterial({
        color: COLORS.blocked, size: pitch * 0.8, sizeAttenuation: true, transparent: true, opacity: 0.55 })));
    }
    this.render();
  }

  // free cells that are no movement point for the arm, one colour per reason:
  // byReason {reason: [1-based point numbers]}, lattice places them (grid.js Lattice)
  setRobotBlocked(byReason, lattice) {
    this._clear('robotBlocked');
    this.robotBlockedCounts = {};
    if (byReason && lattice) {
      const m = new THREE.Matrix4();
      for (const [reason, points] of Object.entries(byReason)) {
        const color = REASON_COLORS[reason];
        if (color === undefined || !points.length) continue;
        // unreachable cells are most of a workspace: smaller and fainter than the others
        const far = reason === 'unreachable';
        const size = Math.min(...lattice.pitch) * (far ? 0.25 : 0.45);
        const cubes = new THREE.InstancedMesh(new THREE.BoxGeometry(size, size, size),
          new THREE.MeshLambertMaterial({ color, transparent: true, opacity: far ? 0.35 : 0.8 }), points.length);
        points.forEach((p, i) => { const c = lattice.point(p); cubes.setMatrixAt(i, m.makeTranslation(c[0], c[1], c[2])); });
        cubes.userData.reason = reason;
        this.layers.robotBlocked.add(cubes);
        this.robotBlockedCounts[reason] = points.length;
      }
    }
    this.render();
  }

  // targets: [[x, y, z] | null]; visit: {targetIndex: visit number} or null
  setTargets(targets, visit = null, radius = null) {
    this._clear('targets');
    this.labels = this.labels.filter((l) => l.kind !== 'target');
    const r = radius || this.marker;
    const geo = new THREE.SphereGeometry(r, 16, 10);
    const mat = new THREE.MeshLambertMaterial({ color: COLORS.target });
    targets.forEach((t, i) => {
      if (!t) return;
      const m = new THREE.Mesh(geo, mat);
      m.position.set(...t);
      this.layers.targets.add(m);
      const v = visit && visit[i] !== undefined ? ` · visit ${visit[i]}` : '';
      this.labels.push({ kind: 'target', pos: m.position.clone(), text: `${i + 1}${v}`, visit: !!v });
    });
    this._syncLabels();
    this.render();
  }

  // smooth, grid: [[x, y, z]]; closest: [x, y, z] or null
  setPaths(smooth, grid, closest = null) {
    this._clear('paths');
    if (grid && grid.length > 1) this.layers.paths.add(tube(grid, this.marker * 0.22, COLORS.grid));
    if (smooth && smooth.length > 1) this.layers.paths.add(tube(smooth, this.marker * 0.38, COLORS.smooth));
    if (closest) {
      // larger than a target's marker: the closest point is often a target itself
      const m = new THREE.Mesh(new THREE.SphereGeometry(this.marker * 1.35, 16, 10),
        new THREE.MeshLambertMaterial({ color: COLORS.minclear, transparent: true, opacity: 0.8 }));
      m.position.set(...closest);
      this.layers.paths.add(m);
    }
    this.render();
  }

  triangles() {
    let n = 0;
    this.layers.meshes.traverse((o) => { if (o.userData.triangles) n += o.userData.triangles; });
    return n;
  }

  // the box that frames the scene: workspace, meshes and primitives
  bounds() {
    const box = new THREE.Box3();
    if (this.workspace) box.union(this.workspace);
    for (const k of ['meshes', 'primitives']) if (this.layers[k].children.length) box.expandByObject(this.layers[k]);
    return box;
  }

  fit() {
    const box = this.bounds();
    if (box.isEmpty()) return;
    const c = box.getCenter(new THREE.Vector3()), r = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-6);
    const dist = r / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2)) * 1.05;
    const dir = new THREE.Vector3(0.55, -0.75, 0.5).normalize();
    this.camera.position.copy(c).addScaledVector(dir, dist);
    this.camera.near = dist / 1000;
    this.camera.far = dist * 10;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(c);
    this.controls.update();
    this.render();
  }

  _syncLabels() {
    this.labelsEl.replaceChildren();
    for (const l of this.labels) {
      l.el = document.createElement('div');
      l.el.className = l.visit ? 'lbl visit' : 'lbl';
      l.el.textContent = l.text;
      this.labelsEl.append(l.el);
    }
  }

  _placeLabels() {
    const w = this.container.clientWidth, h = this.container.clientHeight, v = new THREE.Vector3();
    for (const l of this.labels) {
      v.copy(l.pos).project(this.camera);
      const show = v.z < 1 && Math.abs(v.x) <= 1.05 && Math.abs(v.y) <= 1.05;
      l.el.hidden = !show;
      l.el.style.left = `${((v.x + 1) / 2) * w}px`;
      l.el.style.top = `${((1 - v.y) / 2) * h}px`;
    }
  }

  // a click (not a drag) on the canvas: onPick({kind: 'surface'|'plane', point, normal})
  _pickHandlers() {
    const canvas = this.renderer.domElement;
    let down = null;
    canvas.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
    canvas.addEventListener('pointerup', (e) => {
      if (!down || e.button !== 0) return;
      const moved = Math.hypot(e.clientX - down[0], e.clientY - down[1]);
      down = null;
      if (moved > 4 || !this.onPick) return;
      const hit = this.pick(e.clientX, e.clientY);
      if (hit) this.onPick(hit);
    });
  }

  // client (page) coordinates of a world point, for automation: [x, y] or null when behind
  screenOf(p) {
    const v = new THREE.Vector3(...p).project(this.camera), rect = this.renderer.domElement.getBoundingClientRect();
    if (v.z >= 1) return null;
    return [rect.left + ((v.x + 1) / 2) * rect.width, rect.top + ((1 - v.y) / 2) * rect.height];
  }

  pick(clientX, clientY) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.camera);
    const hits = ray.intersectObjects([this.layers.meshes, this.layers.primitives], true);
    if (hits.length) {
      const h = hits[0];
      const n = h.face.normal.clone().transformDirection(h.object.matrixWorld);
      if (n.dot(ray.ray.direction) > 0) n.negate();     // the side the user looks at
      return { kind: 'surface', point: h.point.toArray(), normal: n.toArray() };
    }
    const p = new THREE.Vector3();
    if (ray.ray.intersectPlane(new THREE.Plane(new THREE.Vector3(0, 0, 1), -this.planeZ), p)) {
      return { kind: 'plane', point: p.toArray(), normal: [0, 0, 1] };
    }
    return null;
  }
}
