// The workbench page: wires the view and the four panels. Talks only to this origin's
// public REST API (docs/api.md).

import { View } from './view.js';
import { ScenePanel } from './scene_panel.js';
import { targetsPanel } from './targets.js';
import { PlanPanel } from './plan_panel.js';
import { ReplayPanel } from './replay.js';
import { $, setStatus } from './util.js';

const view = new View($('#viewport'), $('#labels'));
let scenes = null;

const targets = targetsPanel((values, visit) => view.setTargets(values, visit));

scenes = new ScenePanel(view, {
  onChanged: () => { $('#scene-info').classList.toggle('stale', !!scenes?.built && scenes.dirty); },
  // an example comes with the targets and request `antpath demo` plans in it
  onExample: (ex, lattice) => {
    const list = ex.targets || (lattice && ex.points ? ex.points.map((p) => lattice.point(p)) : null);
    if (list) targets.set(list.map((p) => p.map((v) => Number(v.toPrecision(12)))));
    for (const [id, key] of [['mode-select', 'mode'], ['end-select', 'end'], ['preset-select', 'preset']]) {
      if (ex[key]) $(`#${id}`).value = ex[key];
    }
    if (ex.closed !== undefined) $('#closed-input').checked = !!ex.closed;
    if (ex.seed !== undefined && ex.seed !== null) $('#seed-input').value = String(ex.seed);
  },
});

// a click on an obstacle adds the nearest free point off its surface; elsewhere a point on
// the working plane
view.onPick = ({ kind, point, normal }) => {
  if (!$('#click-adds').checked) return;
  const lat = scenes.built && !scenes.dirty ? scenes.lattice : null;
  let p = point;
  if (kind === 'surface') {
    const pitch = lat ? Math.max(...lat.pitch) : Number($('#pitch-input').value) || 0;
    const off = scenes.toolRadius + 0.5 * pitch + 1e-9;
    p = point.map((v, k) => v + normal[k] * off);
    if (lat) p = lat.nearestFree(p) || p;
  }
  targets.add(p.map((v) => Number(v.toPrecision(6))));
};

$('#plane-z').addEventListener('input', (e) => view.setPlane(Number(e.target.value) || 0));
$('#target-add').addEventListener('click', () => targets.add());
$('#targets-clear').addEventListener('click', () => targets.clear());
$('#fit-view').addEventListener('click', () => view.fit());

const plans = new PlanPanel(view, scenes, targets);
new ReplayPanel(view, scenes, targets, plans);

// for users' own automation (and the tests): the view and the panels
window.antpath = { view, scenes, targets, plans };

view.setPlane(Number($('#plane-z').value) || 0);
view.fit();
setStatus('ready');
document.body.dataset.ready = '1';
