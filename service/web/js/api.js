// The REST API client: same origin only, every error an ApiError carrying the problem
// document (RFC 9457: type, title, status, detail, field).

export class ApiError extends Error {
  constructor(problem) {
    super(problem.detail || problem.title || `HTTP ${problem.status}`);
    this.problem = problem;
    this.status = problem.status;
    this.field = problem.field || null;
    this.detail = this.message;
  }
}

async function call(method, path, { json, body, headers = {}, raw = false } = {}) {
  const init = { method, headers: { ...headers } };
  if (json !== undefined) {
    init.body = JSON.stringify(json);
    init.headers['Content-Type'] = 'application/json';
  } else if (body !== undefined) {
    init.body = body;
  }
  let res;
  try {
    res = await fetch(path, init);
  } catch (exc) {
    throw new ApiError({ status: 0, title: 'network error', detail: `the server did not answer (${exc.message})` });
  }
  if (!res.ok && res.status !== 206) {
    let problem;
    try { problem = await res.json(); } catch { problem = null; }
    if (!problem || typeof problem !== 'object') {
      problem = { status: res.status, title: res.statusText, detail: `HTTP ${res.status} ${res.statusText}` };
    }
    throw new ApiError(problem);
  }
  if (raw) return res;
  if (res.status === 204) return null;
  return res.json();
}

export const api = {
  uploadMesh(name, data) {
    return call('POST', `/meshes?filename=${encodeURIComponent(name)}`,
      { body: data, headers: { 'Content-Type': 'application/octet-stream' } });
  },
  meshFile(id) { return call('GET', `/meshes/${id}/file`, { raw: true }).then((r) => r.arrayBuffer()); },
  getMesh(id) { return call('GET', `/meshes/${id}`); },
  createScene(doc) { return call('POST', '/scenes', { json: doc }); },
  getScene(id) { return call('GET', `/scenes/${id}`); },
  gridRange(id, range) {
    return call('GET', `/scenes/${id}/grid.npz`, { raw: true, headers: range ? { Range: range } : {} });
  },
  createPlan(req) { return call('POST', '/plans', { json: req }); },
  getPlan(id) { return call('GET', `/plans/${id}`); },
  cancelPlan(id) { return call('DELETE', `/plans/${id}`); },
  replay(data) {
    return call('POST', '/runs/replay', { body: data, headers: { 'Content-Type': 'application/octet-stream' } });
  },
  uploadRobot(name, data) {
    return call('POST', `/robots?filename=${encodeURIComponent(name)}`,
      { body: data, headers: { 'Content-Type': 'application/octet-stream' } });
  },
  listRobots() { return call('GET', '/robots'); },
  getRobot(id) { return call('GET', `/robots/${encodeURIComponent(id)}`); },
  robotLink(url) { return call('GET', url, { raw: true }).then((r) => r.arrayBuffer()); },
  robotFk(id, body) { return call('POST', `/robots/${encodeURIComponent(id)}/fk`, { json: body }); },
  robotPoints(sceneId) { return call('GET', `/scenes/${sceneId}/robot-points`); },
  examples() { return call('GET', '/web/examples.json'); },
  exampleDoc(url) { return call('GET', url); },
  exampleFile(url) { return call('GET', url, { raw: true }).then((r) => r.arrayBuffer()); },
};

export const urls = {
  waypointsTxt: (id) => `/plans/${id}/waypoints.txt`,
  waypointsCsv: (id) => `/plans/${id}/waypoints.csv`,
  mcap: (id) => `/runs/${id}.mcap`,
  // GET /plans/{id}/program (docs/programs.md): defaults for orientation, speed and blend
  program: (id, format) => `/plans/${id}/program?format=${encodeURIComponent(format)}`,
};
