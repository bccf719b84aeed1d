// Small DOM helpers and the one way API errors reach the page: the problem's `detail`,
// next to the field it names.

export const $ = (sel, root = document) => root.querySelector(sel);
export const $$ = (sel, root = document) => [...root.querySelectorAll(sel)];

export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else if (k === 'dataset') Object.assign(e.dataset, v);
    else e.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children) if (c !== null && c !== undefined) e.append(c);
  return e;
}

// a number for display: 6 significant digits, plain (no exponent for ordinary sizes)
export function num(x, digits = 6) {
  if (x === null || x === undefined || !Number.isFinite(x)) return '—';
  return String(Number(x.toPrecision(digits)));
}

export const fmtVec = (v) => `(${v.map((x) => num(x, 4)).join(', ')})`;

// Put `message` in the [data-err] slot that best matches `field` (dotted path), else in
// the slot `fallback`; mark inputs whose data-field equals the field.
export function showError(field, message, fallback) {
  const slots = $$('[data-err]');
  let best = null;
  if (field) {
    for (const s of slots) {
      const key = s.dataset.err;
      if (field === key || field.startsWith(`${key}.`) || field.startsWith(`${key}[`)) {
        if (!best || key.length > best.dataset.err.length) best = s;
      }
    }
  }
  best = best || slots.find((s) => s.dataset.err === fallback) || slots[0];
  // under its own field the message need not name it again ("pitch: pitch: ..." otherwise)
  const own = field && best.dataset.err === field && message.startsWith(`${field}: `);
  best.textContent = own ? message.slice(field.length + 2) : message;
  for (const input of $$('[data-field]')) if (field && input.dataset.field === field) input.classList.add('bad');
  return best;
}

export function clearErrors(...keys) {
  for (const s of $$('[data-err]')) if (!keys.length || keys.includes(s.dataset.err)) s.textContent = '';
  for (const i of $$('.bad')) i.classList.remove('bad');
}

export function setStatus(text, busy = false) {
  const s = $('#status');
  s.textContent = text;
  s.classList.toggle('busy', busy);
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
