// Step 3: POST /plans, the progress bar from GET /plans/{id}, cancel (DELETE), and the
// result: path drawn (smoothed and grid path), visiting order, figures, legs, downloads.

import { api, urls } from './api.js';
import { Arm, ArmPlayer, robotIdOf } from './robot.js';
import { $, el, num, fmtVec, showError, clearErrors, setStatus, sleep } from './util.js';

const POLL_MS = 150;

export class PlanPanel {
  constructor(view, scenePanel, targets) {
    this.view = view;
    this.scenes = scenePanel;
    this.targets = targets;
    this.current = null;       // id of the plan being watched
    this.shownPlan = null;
    $('#plan-button').addEventListener('click', () => this.plan());
    $('#program-format').addEventListener('change', () => this.programLink());
    $('#cancel-button').addEventListener('click', () => this.cancel());
    this.arm = new Arm(view);
    this.player = new ArmPlayer(this.arm, { slider: $('#arm-vertex'), play: $('#arm-play'), label: $('#arm-state') });
  }

  // the arm of a robot plan: drawn at its first vertex, the slider and play to move it
  async showArm(result, robot) {
    const box = $('#arm-controls');
    const has = !!(result.joints && result.joints.length);
    box.hidden = !has;
    delete document.body.dataset.armReady;
    if (!has) { this.player.setPlan(null, null); return; }
    const r = result.robot || {};
    $('#result-robot').textContent = `${r.model || robotIdOf(robot) || '?'} · ${(result.configuration || [])
      .slice(0, 1).map((c) => `${c.shoulder ? 'front' : 'rear'}/${c.elbow ? 'up' : 'down'}/${c.wrist ? 'flip' : 'noflip'}`)}`;
    $('#result-link-clearance').textContent = num(result.min_link_clearance);
    const motions = result.motions || [];
    const joint = motions.filter((m) => m === 'joint').length;
    $('#result-motions').textContent = `${motions.length - joint} linear, ${joint} joint`;
    if (!robotIdOf(robot)) {
      $('#arm-state').textContent = 'the arm of a URDF robot is not stored on this server: upload it (POST /robots) to see it';
      return;
    }
    try {
      await this.player.setPlan(result, robot);
      document.body.dataset.armReady = '1';
    } catch (exc) {
      $('#arm-state').textContent = `the arm cannot be drawn: ${exc.detail || exc.message}`;
    }
  }

  request(sceneId, waypoints) {
    const req = { scene_id: sceneId, waypoints, mode: $('#mode-select').value, end: $('#end-select').value,
      closed: $('#closed-input').checked, preset: $('#preset-select').value };
    const seed = $('#seed-input').value.trim();
    if (seed !== '') req.seed = Number(seed);
    return req;
  }

  async plan() {
    clearErrors('plan', 'waypoints');
    this.targets.clearErrors();
    const wps = this.targets.values();
    let bad = false;
    wps.forEach((w, i) => { if (!w) bad = this.targets.showRowError(i, 'enter numbers for x, y and z') || bad; });
    if (wps.length < 2) { showError('waypoints', 'add at least two targets', 'waypoints'); bad = true; }
    if (bad) return;
    $('#plan-button').disabled = true;
    try {
      const scene = this.scenes.dirty ? await this.scenes.build() : this.scenes.built;
      setStatus('submitting the plan…', true);
      const plan = await api.createPlan(this.request(scene.id, wps));
      await this.watch(plan);
    } catch (exc) {
      if (exc.problem) this.showProblem(exc.problem);
      setStatus('plan refused');
    } finally {
      $('#plan-button').disabled = false;
      $('#cancel-button').disabled = true;
    }
  }

  showProblem(p) {
    const m = /^waypoints\[(\d+)\]/.exec(p.field || '');
    if (m && this.targets.showRowError(Number(m[1]), p.detail)) return;
    if (p.leg && p.leg.length === 2) {
      this.targets.showRowError(p.leg[1], p.detail);
      return;
    }
    showError((p.field || '').startsWith('waypoints') ? 'waypoints' : 'plan', p.detail, 'plan');
  }

  async watch(plan) {
    this.current = plan.id;
    $('#cancel-button').disabled = false;
    $('#plan-result').hidden = true;
    delete document.body.dataset.planId;
    for (;;) {
      this.progress(plan);
      if (['done', 'failed', 'cancelled'].includes(plan.status)) break;
      await sleep(POLL_MS);
      if (this.current !== plan.id) return;
      plan = await api.getPlan(plan.id);
    }
    if (plan.status === 'done') {
      const robot = this.scenes.builtDoc ? JSON.parse(this.scenes.builtDoc).robot : null;
      this.showResult(plan.result, { planId: plan.id, lattice: this.scenes.lattice, robot });
      setStatus(`plan ${plan.id.slice(0, 8)} done`);
    } else if (plan.status === 'failed') {
      this.showProblem(plan.error || { detail: 'the plan failed' });
      setStatus('plan failed');
    } else {
      setStatus('plan cancelled');
    }
  }

  progress(plan) {
    const p = plan.progress || {};
    const bar = $('#plan-progress');
    const legs = p.legs || [];
    let fraction = p.fraction, estimated = false;
    if (fraction === null || fraction === undefined) {
      // auto mode: the total is unknown up front; estimate it from the pairs still to solve
      const n = (plan.request.waypoints || plan.request.points || []).length;
      const pairs = plan.request.mode === 'auto' ? (n * (n - 1)) / 2 : n - 1;
      const perLeg = legs.length ? legs[0].total : 0;
      const total = pairs * perLeg + (p.tsp ? p.tsp.total : 0);
      fraction = total > 0 ? Math.min(p.done / total, 0.99) : 0;
      estimated = true;
    }
    bar.value = plan.status === 'done' ? 1 : fraction;
    const leg = legs.find((l) => l.done < l.total) || legs[legs.length - 1];
    const where = p.tsp && p.tsp.done < p.tsp.total ? `, order: colony ${p.tsp.done}/${p.tsp.total}`
      : leg ? `, leg ${leg.leg[0] + 1} → ${leg.leg[1] + 1}: colony ${leg.done}/${leg.total}` : '';
    $('#plan-state').textContent = `${plan.status}${plan.status === 'running' ? where : ''}` +
      (p.total ? ` (${p.done}/${p.total} colonies)` : p.done ? ` (${p.done} colonies${estimated ? `, ≈${Math.round(fraction * 100)} %` : ''})` : '');
    $('#plan-state').dataset.status = plan.status;
  }

  // the robot program of the plan shown (a recording opened from a file has no plan here)
  programLink() {
    const a = $('#download-program');
    $('#program-downloads').hidden = !this.shownPlan;
    if (this.shownPlan) a.href = urls.program(this.shownPlan, $('#program-format').value);
  }

  async cancel() {
    if (!this.current) return;
    try {
      const plan = await api.cancelPlan(this.current);
      this.progress(plan);
    } catch (exc) {
      showError('plan', exc.detail, 'plan');
    }
  }

  // result: the plan's result document; planId null for a recording opened from a file
  showResult(result, { planId = null, lattice = null, mcapUrl = null, robot = null } = {}) {
    const legs = result.legs || [];
    const optimum = legs.reduce((s, l) => s + l.optimum, 0);
    const gap = optimum > 0 ? result.grid_length / optimum - 1 : 0;
    $('#result-length').textContent = num(result.length);
    $('#result-grid-length').textContent = num(result.grid_length);
    $('#result-optimum').textContent = num(optimum);
    $('#result-gap').textContent = `${num(gap * 100, 4)} %`;
    $('#result-clearance').textContent = result.min_clearance === null || result.min_clearance === undefined
      ? 'Infinity' : num(result.min_clearance);     // null: nothing to collide with
    const wc = result.waypoint_clearance || [];
    let k = -1;
    wc.forEach((c, i) => { if (c !== null && (k < 0 || c < wc[k])) k = i; });
    const closest = k >= 0 ? result.waypoints[k] : null;
    $('#result-clearance-where').textContent = closest ? `#${k + 1} ${fmtVec(closest)} (${num(wc[k], 4)})` : '—';
    const order = result.order || [];
    $('#result-order').textContent = order.map((i) => i + 1).join(' → ');
    $('#result-seed').textContent = String(result.seed);
    $('#result-plan-id').textContent = planId || '(recording)';
    const tbody = $('#leg-table tbody');
    tbody.replaceChildren(...legs.map((l) => el('tr', {},
      el('td', { text: `${l.from + 1} → ${l.to + 1}` }), el('td', { class: 'num', text: num(l.length, 5) }),
      el('td', { class: 'num', text: num(l.grid_length, 5) }), el('td', { class: 'num', text: num(l.optimum, 5) }),
      el('td', { class: 'num', text: `${num(l.gap * 100, 3)} %` }))));
    const links = { 'download-waypoints': planId && urls.waypointsTxt(planId),
      'download-csv': planId && urls.waypointsCsv(planId), 'download-mcap': planId ? urls.mcap(planId) : mcapUrl };
    for (const [id, href] of Object.entries(links)) {
      const a = $(`#${id}`);
      a.hidden = !href;
      if (href) a.href = href;
    }
    $('#download-mcap').setAttribute('download', planId ? `${planId}.mcap` : 'recording.mcap');
    this.shownPlan = planId;
    this.programLink();
    const visit = {};
    order.forEach((t, i) => { if (visit[t] === undefined) visit[t] = i + 1; });
    this.targets.setVisit(visit);
    const grid = [];
    if (lattice) {
      for (const l of legs) for (const p of l.points) {
        const q = lattice.point(p);
        const last = grid[grid.length - 1];
        if (!last || last.some((v, i) => v !== q[i])) grid.push(q);
      }
    }
    this.view.setPaths(result.waypoints, grid, closest);
    this.showArm(result, robot);
    $('#plan-result').hidden = false;
    $('#plan-progress').value = 1;
    if (planId) document.body.dataset.planId = planId;
    else delete document.body.dataset.planId;
  }
}
