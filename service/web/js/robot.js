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

// Plays a plan: the arm at any vertex (a slider) and the motion through them (play), on the
// timeline of vertexTimes().
export class ArmPlayer {
  constructor(arm, { slider, play, label }) {
    this.arm = arm;
    this.slider = slider;
    this.play = play;
    this.label = label;
    this.poses = null;       // (S, 7, 4, 4) dense samples
    this.times = [];         // vertex times (s)
    this.n = 0;              // vertices
    this.k = SAMPLES_PER_SEGMENT;
    this.vertex = 0;
    this.playing = false;
    slider.addEventListener('input', () => this.show(Number(slider.value)));
    play.addEventListener('click', () => (this.playing ? this.stop() : this.start()));
  }

  // result: the plan's result (joints, timing); robot: the scene document's robot entry
  async setPlan(result, robot) {
    this.stop();
    this.poses = null;
    const id = robotIdOf(robot);
    if (!id || !result?.joints?.length) {
      this.arm.hide();
      return false;
    }
    await this.arm.load(id);
    const joints = result.joints;
    // at most MAX_FK (10,000) configurations in one request
    this.k = Math.max(1, Math.min(SAMPLES_PER_SEGMENT, Math.floor(9999 / Math.max(1, joints.length - 1))));
    const fk = await api.robotFk(id, { joints: densify(joints, this.k), base: robot.base || null, tcp: robot.tcp || null });
    this.poses = fk.poses;
    this.n = joints.length;
    this.times = vertexTimes(result, this.n);
    this.slider.max = String(this.n - 1);
    this.slider.value = '0';
    this.show(0);
    return true;
  }

  // the arm at vertex k (0-based)
  show(k) {
    if (!this.poses) return;
    this.vertex = Math.max(0, Math.min(this.n - 1, k));
    this.slider.value = String(this.vertex);
    this._at(this.vertex * this.k);
    this.label.textContent = `vertex ${this.vertex + 1}/${this.n} · t ${this.times[this.vertex].toFixed(2)} s`;
    document.body.dataset.armVertex = String(this.vertex);
  }

  _at(sample) {
    this.arm.pose(this.poses[Math.max(0, Math.min(this.poses.length - 1, sample))]);
  }

  start() {
    if (!this.poses || this.n < 2) return;
    this.playing = true;
    this.play.textContent = '⏸ pause';
    const total = this.times[this.n - 1];
    const t0 = performance.now() - (this.vertex >= this.n - 1 ? 0 : this.times[this.vertex] * 1000);
    const step = (now) => {
      if (!this.playing) return;
      const t = Math.min((now - t0) / 1000, total);
      // the segment t falls in, and the sample within it
      let i = 0;
      while (i < this.n - 2 && this.times[i + 1] <= t) i++;
      const span = this.times[i + 1] - this.times[i];
      const f = span > 0 ? (t - this.times[i]) / span : 1;
      this._at(i * this.k + Math.round(f * this.k));
      this.vertex = f >= 1 ? i + 1 : i;
      this.slider.value = String(this.vertex);
      this.label.textContent = `t ${t.toFixed(2)} / ${total.toFixed(2)} s`;
      if (t >= total) {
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
