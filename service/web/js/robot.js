// The arm in the view: its link meshes from the API (GET /robots/{id}/links/{link}, binary
// STL in each link's frame), placed by the link poses the server computes
// (POST /robots/{id}/fk: exact, the planner's own forward kinematics), and a player that
// animates a plan's motion through its vertices.

import * as THREE from '../vendor/three/three.module.js';
import { STLLoader } from '../vendor/three/STLLoader.js';
import { api } from './api.js';

const LINK_COLOR = 0xf59e0b;
// joint-space samples drawn per segment while the plan plays
export const SAMPLES_PER_SEGMENT = 12;
// seconds per segment on the player's timeline when the result has no timing (as the
// recording's /robot/tf without issue 25's timing)
export const DEFAULT_SEGMENT_S = 1.0;
// most configurations of one POST /robots/{id}/fk (robot_models.MAX_FK)
export const MAX_FK = 10_000;

// the robot id of a scene document's robot entry (built-in model or uploaded robot_id)
export function robotIdOf(robot) {
  if (!robot) return null;
  return robot.model || robot.robot_id || null;
}

// seconds from the start to each vertex: timing.segment_times_s when it fits, else 1 s each
export function vertexTimes(result, n) {
  const seg = result?.timing?.segment_times_s;
  const ok = Array.isArray(seg) && seg.length === n - 1 && seg.every((t) => Number.isFinite(t) && t >= 0);
  const out = [0];
  for (let i = 0; i < n - 1; i++) out.push(out[i] + (ok ? seg[i] : DEFAULT_SEGMENT_S));
  return out;
}

// joints (P, 6) -> dense samples: each segment cut in `k` equal joint steps (a "joint"
// motion is exactly that; a "linear" one moves the TCP on the segment, drawn here through
// the same joint interpolation between its two certified ends)
export function densify(joints, k = SAMPLES_PER_SEGMENT) {
  const out = [];
  for (let i = 0; i < joints.length - 1; i++) {
    for (let s = 0; s < k; s++) {
      const f = s / k;
      out.push(joints[i].map((q, j) => q + (joints[i + 1][j] - q) * f));
    }
  }
  if (joints.length) out.push(joints[joints.length - 1].slice());
  return out;
}

export class Arm {
  constructor(view) {
    this.view = view;
    this.layer = view.layers.robot;
    this.id = null;
    this.summary = null;
    this.bodies = [];        // one Group per body (null without geometry), matrices set by pose()
    this.loading = null;
  }

  // load the robot's summary and link meshes once (a second call with the same id reuses them)
  load(id) {
    if (this.id === id && this.loading) return this.loading;
    this.id = id;
    this.loading = this._load(id);
    return this.loading;
  }

  async _load(id) {
    this.clear();
    const summary = await api.getRobot(id);
    const material = new THREE.MeshLambertMaterial({ color: LINK_COLOR, side: THREE.DoubleSide });
    const loader = new STLLoader();
    const meshes = await Promise.all(summary.links.map((l) => (l.mesh ? api.robotLink(l.mesh) : null)));
    if (this.id !== id) return summary;
    this.bodies = meshes.map((data) => {
      const g = new THREE.Group();
      g.matrixAutoUpdate = false;
      g.visible = false;                 // until pose() places it
      if (data) {
        const geometry = loader.parse(data);
        geometry.computeVertexNormals();
        g.add(new THREE.Mesh(geometry, material));
      }
      this.layer.add(g);
      return g;
    });
    this.summary = summary;
    return summary;
  }

  clear() {
    this.layer.traverse((o) => { if (o.geometry) o.geometry.dispose(); });
    this.layer.clear();
    this.bodies = [];
    this.summary = null;
    this.view.render();
  }

  // frames: (7, 4, 4) row-major body poses in the scene (FkOut.poses[i])
  pose(frames) {
    frames.forEach((m, i) => {
      const g = this.bodies[i];
      if (!g) return;
      g.matrix.set(...m[0], ...m[1], ...m[2], ...m[3]);
      g.matrixWorldNeedsUpdate = true;
      g.visible = true;
    });
    this.view.render();
  }

  hide() {
    for (const g of this.bodies) g.visible = false;
    this.view.render();
  }
}

// the motion to play: the result's sampled trajectory ({t, joints}, issue 25) when it fits
// one FK request, else each segment cut in k joint-space steps on vertexTimes()
export function motionSamples(result, k = SAMPLES_PER_SEGMENT) {
  const tr = result.trajectory;
  if (tr && Array.isArray(tr.t) && Array.isArray(tr.joints) && tr.t.length === tr.joints.length &&
      tr.t.length >= 2 && tr.t.length <= MAX_FK && tr.t.every((t, i) => i === 0 || t >= tr.t[i - 1])) {
    return { times: tr.t, joints: tr.joints };
  }
  const joints = result.joints, vt = vertexTimes(result, joints.length);
  const times = [];
  for (let i = 0; i < joints.length - 1; i++) for (let s = 0; s < k; s++) times.push(vt[i] + ((vt[i + 1] - vt[i]) * s) / k);
  times.push(vt[vt.length - 1]);
  return { times, joints: densify(joints, k) };
}

// Plays a plan: the arm at any vertex (a slider) and the motion through them (play), on the
// plan's timeline (motionSamples).
export class ArmPlayer {
  constructor(arm, { slider, play, label }) {
    this.arm = arm;
    this.slider = slider;
    this.play = play;
    this.label = label;
    this.vertexPoses = null; // (P, 7, 4, 4) the arm at each vertex
    this.poses = null;       // (S, 7, 4, 4) the motion's samples
    this.times = [];         // the samples' times (s)
    this.vertexTimes = [];   // the vertices' times (s)
    this.n = 0;              // vertices
    this.vertex = 0;
    this.playing = false;
    slider.addEventListener('input', () => this.show(Number(slider.value)));
    play.addEventListener('click', () => (this.playing ? this.stop() : this.start()));
  }

  // result: the plan's result (joints, timing, trajectory); robot: the scene's robot entry
  async setPlan(result, robot) {
    this.stop();
    this.poses = this.vertexPoses = null;
    const id = robotIdOf(robot);
    if (!id || !result?.joints?.length) {
      this.arm.hide();
      return false;
    }
    await this.arm.load(id);
    const joints = result.joints;
    const frame = { base: robot.base || null, tcp: robot.tcp || null };
    // at most MAX_FK configurations in one request
    const k = Math.max(1, Math.min(SAMPLES_PER_SEGMENT, Math.floor((MAX_FK - 1) / Math.max(1, joints.length - 1))));
    const motion = motionSamples(result, k);
    const [atVertices, along] = await Promise.all([
      api.robotFk(id, { joints, ...frame }), api.robotFk(id, { joints: motion.joints, ...frame })]);
    this.vertexPoses = atVertices.poses;
    this.poses = along.poses;
    this.times = motion.times;
    this.n = joints.length;
    this.vertexTimes = vertexTimes(result, this.n);
    this.slider.max = String(this.n - 1);
    this.show(0);
    return true;
  }

  // the arm at vertex k (0-based), exactly its planned configuration
  show(k) {
    if (!this.vertexPoses) return;
    this.vertex = Math.max(0, Math.min(this.n - 1, k));
    this.slider.value = String(this.vertex);
    this.arm.pose(this.vertexPoses[this.vertex]);
    this.label.textContent = `vertex ${this.vertex + 1}/${this.n} · t ${this.vertexTimes[this.vertex].toFixed(2)} s`;
    document.body.dataset.armVertex = String(this.vertex);
  }

  start() {
    if (!this.poses || this.n < 2) return;
    this.playing = true;
    this.play.textContent = '⏸ pause';
    const t1 = this.times[this.times.length - 1], t00 = this.times[0];
    const from = this.vertex >= this.n - 1 ? t00 : this.vertexTimes[this.vertex];
    const t0 = performance.now() - (from - t00) * 1000;
    let j = 0;
    const step = (now) => {
      if (!this.playing) return;
      const t = Math.min(t00 + (now - t0) / 1000, t1);
      while (j < this.times.length - 1 && this.times[j + 1] <= t) j++;
      this.arm.pose(this.poses[j]);
      let v = 0;
      while (v < this.n - 1 && this.vertexTimes[v + 1] <= t) v++;
      this.vertex = v;
      this.slider.value = String(v);
      this.label.textContent = `t ${t.toFixed(2)} / ${t1.toFixed(2)} s`;
      if (t >= t1) {
        this.stop();
        this.show(this.n - 1);
        document.body.dataset.armPlayed = '1';
        return;
      }
      requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  }

  stop() {
    this.playing = false;
    this.play.textContent = '▶ play';
  }
}
