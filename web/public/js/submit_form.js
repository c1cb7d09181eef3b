// The sweep submission form: base spec, grid lists and seeds, posted to
// POST /api/v1/sweeps with the admin token; the server's validation message is shown
// beside the field it names.
import { ApiError, SPEC_KEYS, postJson } from './api.js';

const TOKEN_KEY = 'shearflow.adminToken';

// A typed value from a text field: a number when it reads as one, else the text
// itself, so that the server (not the page) judges it and names what is wrong.
function typedValue(text, kind) {
  const trimmed = text.trim();
  if (kind === 'number' && trimmed !== '' && Number.isFinite(Number(trimmed))) return Number(trimmed);
  return trimmed;
}

function listValues(text, kind) {
  return text
    .split(/[,\s]+/)
    .filter((item) => item !== '')
    .map((item) => typedValue(item, kind));
}

// Which field a server message is about. Messages name the field in single quotes
// ("spec: 'phi' = 1.5 is invalid: ...", "sweep: 'grid.u' = ...", "sweep: 'seeds' = ...",
// "sweep: grid point {"u":"x"} seed 1: spec: 'u' = ..."): the first quoted name wins.
export function fieldForMessage(message, request) {
  const match = /'([A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)?)(?:\[\d+\])?'/.exec(message || '');
  if (!match) return { field: 'general' };
  const name = match[1];
  if (name === 'name') return { field: 'name' };
  if (name === 'seeds' || name === 'seed' || name === 'base.seed') return { field: 'seeds' };
  if (name.startsWith('grid.')) return { field: 'grid', key: name.slice(5) };
  if (name.startsWith('base.')) return { field: 'base', key: name.slice(5) };
  if (SPEC_KEYS.some((k) => k.key === name)) {
    const inGrid = request?.grid && name in request.grid;
    const inBase = request?.base && name in request.base;
    const fromGridPoint = /grid point/.test(message);
    if (inGrid && (fromGridPoint || !inBase)) return { field: 'grid', key: name };
    return { field: 'base', key: name };
  }
  return { field: 'general' };
}

export class SubmitForm {
  constructor({ tokenInput, onSubmitted }) {
    this.form = document.getElementById('submit-form');
    this.tokenInput = tokenInput;
    this.onSubmitted = onSubmitted;
    this.result = document.getElementById('submit-result');
    this.preview = document.getElementById('submit-preview');
    this.buildRows();
    this.tokenInput.value = localStorage.getItem(TOKEN_KEY) || '';
    this.tokenInput.addEventListener('input', () => localStorage.setItem(TOKEN_KEY, this.tokenInput.value));
    this.form.addEventListener('submit', (event) => {
      event.preventDefault();
      this.submit();
    });
    this.form.addEventListener('input', () => {
      this.preview.textContent = JSON.stringify(this.request(), null, 2);
    });
    this.preview.textContent = JSON.stringify(this.request(), null, 2);
  }

  // One row per spec key: a base value and an optional grid list.
  buildRows() {
    const body = document.getElementById('spec-rows');
    for (const spec of SPEC_KEYS) {
      const row = document.createElement('tr');
      row.dataset.key = spec.key;
      const name = document.createElement('td');
      name.innerHTML = `<label for="base-${spec.key}" class="mono">${spec.key}</label>`;
      const base = document.createElement('td');
      let input;
      if (spec.kind === 'word') {
        input = document.createElement('select');
        input.append(new Option(`(default: ${spec.default})`, ''));
        for (const word of spec.words) input.append(new Option(word, word));
      } else {
        input = document.createElement('input');
        input.type = 'text';
        input.inputMode = 'decimal';
        input.placeholder = spec.default === null ? 'required'
          : spec.kind === 'numbers' ? 'e.g. 0.004, 0.003 (protocol glass)' : `default ${spec.default}`;
      }
      input.id = `base-${spec.key}`;
      input.name = `base.${spec.key}`;
      input.dataset.field = 'base';
      input.dataset.key = spec.key;
      base.append(input);
      const grid = document.createElement('td');
      const gridInput = document.createElement('input');
      gridInput.type = 'text';
      gridInput.id = `grid-${spec.key}`;
      gridInput.name = `grid.${spec.key}`;
      gridInput.dataset.field = 'grid';
      gridInput.dataset.key = spec.key;
      gridInput.placeholder = spec.key === 't_end' ? '' : spec.kind === 'word' ? spec.words.join(', ') : 'e.g. 0.1, 0.2';
      grid.append(gridInput);
      const error = document.createElement('td');
      error.innerHTML = `<span class="field-error" data-error-for="base.${spec.key}"></span>` +
        `<span class="field-error" data-error-for="grid.${spec.key}"></span>`;
      row.append(name, base, grid, error);
      body.append(row);
    }
  }

  // The request body of POST /api/v1/sweeps from the fields.
  request() {
    const base = {};
    const grid = {};
    for (const spec of SPEC_KEYS) {
      const baseText = document.getElementById(`base-${spec.key}`).value;
      if (baseText.trim() !== '') {
        base[spec.key] = spec.kind === 'numbers' ? listValues(baseText, 'number') : typedValue(baseText, spec.kind);
      }
      const gridText = document.getElementById(`grid-${spec.key}`).value;
      if (gridText.trim() !== '') grid[spec.key] = listValues(gridText, spec.kind);
    }
    const request = { name: document.getElementById('sweep-name').value.trim(), base };
    if (Object.keys(grid).length) request.grid = grid;
    const seedsText = document.getElementById('sweep-seeds').value.trim();
    if (seedsText !== '') {
      const values = listValues(seedsText, 'number');
      request.seeds = /[,\s]/.test(seedsText) || seedsText.startsWith('[') ? values : values[0];
    }
    return request;
  }

  clearErrors() {
    for (const node of this.form.querySelectorAll('.field-error')) node.textContent = '';
    document.querySelector('[data-error-for="token"]').textContent = '';
    for (const node of document.querySelectorAll('[aria-invalid="true"]')) node.removeAttribute('aria-invalid');
  }

  // Shows `message` beside the field the server named.
  showError(message, request, status) {
    let target;
    let input = null;
    if (status === 401 || status === 403) {
      target = 'token';
      input = this.tokenInput;
    } else {
      const { field, key } = fieldForMessage(message, request);
      if ((field === 'base' || field === 'grid') && key && SPEC_KEYS.some((k) => k.key === key)) {
        target = `${field}.${key}`;
        input = document.getElementById(`${field}-${key}`);
      } else if (field === 'name') {
        target = 'name';
        input = document.getElementById('sweep-name');
      } else if (field === 'seeds') {
        target = 'seeds';
        input = document.getElementById('sweep-seeds');
      } else {
        target = 'general';
      }
    }
    const slot = document.querySelector(`[data-error-for="${target}"]`);
    slot.textContent = message;
    if (input) {
      input.setAttribute('aria-invalid', 'true');
      input.focus();
    }
    return target;
  }

  async submit() {
    this.clearErrors();
    const request = this.request();
    this.result.textContent = 'submitting…';
    this.result.dataset.state = 'pending';
    try {
      const answer = await postJson('/api/v1/sweeps', request, this.tokenInput.value);
      this.result.dataset.state = 'ok';
      this.result.textContent = `sweep ${answer.sweep_id}: ${answer.jobs} jobs ` +
        `(${answer.created} new, ${answer.existing} already known)`;
      this.onSubmitted(answer);
    } catch (error) {
      this.result.dataset.state = 'error';
      this.result.textContent = 'refused';
      if (error instanceof ApiError) this.showError(error.message, request, error.status);
      else this.showError(`cannot reach the server: ${error.message}`, request, 0);
    }
  }
}
