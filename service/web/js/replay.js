// Step 4: open a recording. POST /runs/replay checks and summarises the file (request,
// scene document, result, legs); the meshes come from the file's own attachments.

import { api } from './api.js';
import { Lattice } from './grid.js';
import { meshAttachments } from './mcap.js';
import { $, num, showError, clearErrors, setStatus } from './util.js';

export class ReplayPanel {
  constructor(view, scenePanel, targets, planPanel) {
    this.view = view;
    this.scenes = scenePanel;
    this.targets = targets;
    this.plans = planPanel;
    this.blobUrl = null;
    $('#replay-input').addEventListener('change', (e) => {
      const f = e.target.files[0];
      if (f) this.open(f).finally(() => { e.target.value = ''; });
    });
  }

  async open(file) {
    clearErrors('replay');
    $('#replay-info').textContent = '';
    setStatus(`reading ${file.name}…`, true);
    try {
      const bytes = new Uint8Array(await file.arrayBuffer());
      const { summary } = await api.replay(bytes);
      let attachments = {};
      try { attachments = meshAttachments(bytes); } catch { attachments = {}; }
      await this.scenes.loadRecorded(summary.scene, attachments);
      const cells = summary.grid_cells || summary.scene.cells;
      const lattice = new Lattice({ cells_xyz: cells, workspace: summary.scene.workspace });
      // the scene line says which scene is shown now: the recording's (not built here yet)
      const nm = this.scenes.meshes.length, np = this.scenes.primitives.length;
      $('#scene-info').textContent = `recording's scene ${(summary.scene_hash || '').slice(0, 12)}: ` +
        `${cells.join(' × ')} cells, ${nm} mesh${nm === 1 ? '' : 'es'}` +
        (np ? `, ${np} other obstacle${np === 1 ? '' : 's'}` : '') +
        `; pitch ${lattice.pitch.map((p) => num(p, 4)).join(' / ')}; not built here yet (Build scene or Plan builds it)`;
      const req = summary.request || {};
      const targets = req.waypoints || (req.points || []).map((p) => lattice.point(p));
      this.targets.set(targets);
      for (const [id, key] of [['mode-select', 'mode'], ['end-select', 'end'], ['preset-select', 'preset']]) {
        if (req[key]) $(`#${id}`).value = req[key];
      }
      $('#closed-input').checked = !!req.closed;
      $('#seed-input').value = req.seed ?? '';
      if (this.blobUrl) URL.revokeObjectURL(this.blobUrl);
      this.blobUrl = URL.createObjectURL(new Blob([bytes], { type: 'application/octet-stream' }));
      this.view.fit();
      const r = summary.result;
      if (r) {
        this.plans.showResult(r, { lattice, mcapUrl: this.blobUrl, robot: summary.scene.robot || null });
      } else {
        this.view.setPaths(null, null);
        $('#plan-result').hidden = true;
      }
      $('#replay-info').textContent = `${file.name}: status ${summary.status}` +
        (r ? `, ${r.waypoints.length} path points, length ${num(r.length)}, seed ${r.seed}` : '') +
        (summary.status_message ? ` (${summary.status_message})` : '');
      document.body.dataset.replay = summary.status;
      setStatus('recording opened');
    } catch (exc) {
      showError('replay', exc.detail || exc.message, 'replay');
      setStatus('');
    }
  }
}
