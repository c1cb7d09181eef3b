// Sweeps and jobs: state, progress (simulated time / t_end), attempts, worker, ETA,
// refreshed by polling /api/v1/status, /api/v1/sweeps and /api/v1/jobs.
import { getJson, postJson } from './api.js';

const STATES = ['queued', 'running', 'completed', 'failed', 'cancelled'];

export function formatDuration(seconds) {
  if (seconds === null || seconds === undefined || !Number.isFinite(seconds)) return '—';
  if (seconds < 1) return '< 1 s';
  const s = Math.round(seconds);
  const d = Math.floor(s / 86400);
  const h = Math.floor((s % 86400) / 3600);
  const m = Math.floor((s % 3600) / 60);
  const rest = s % 60;
  if (d > 0) return `${d} d ${h} h`;
  if (h > 0) return `${h} h ${m} min`;
  if (m > 0) return `${m} min ${rest} s`;
  return `${rest} s`;
}

export function formatNumber(value, digits = 3) {
  if (value === null || value === undefined || !Number.isFinite(value)) return '—';
  if (value === 0) return '0';
  const magnitude = Math.abs(value);
  if (magnitude >= 1e5 || magnitude < 1e-3) return value.toExponential(digits - 1);
  return String(Number(value.toPrecision(digits)));
}

function element(tag, attributes = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) {
    if (key === 'class') node.className = value;
    else if (key === 'text') node.textContent = value;
    else if (key.startsWith('on')) node.addEventListener(key.slice(2), value);
    else node.setAttribute(key, value);
  }
  for (const child of children) node.append(child);
  return node;
}

// A progress bar whose fraction is kept in data-progress for tests and tooltips.
export function progressBar(fraction, label) {
  const clamped = Math.max(0, Math.min(1, Number.isFinite(fraction) ? fraction : 0));
  const bar = element('div', {
    class: 'bar',
    role: 'progressbar',
    'aria-valuemin': '0',
    'aria-valuemax': '1',
    'aria-valuenow': String(clamped),
    'data-progress': String(clamped),
  });
  const fill = element('div', { class: 'fill' });
  fill.style.width = `${(100 * clamped).toFixed(1)}%`;
  bar.append(fill, element('span', { class: 'bar-label', text: label }));
  return bar;
}

function stateBadges(byState) {
  const box = element('span', { class: 'badges' });
  for (const state of STATES) {
    const count = byState?.[state] ?? 0;
    if (count > 0) box.append(element('span', { class: `badge state-${state}`, text: `${count} ${state}` }));
  }
  return box;
}

function sweepFinished(sweep) {
  const s = sweep.jobs_by_state || {};
  return (s.queued ?? 0) === 0 && (s.running ?? 0) === 0;
}

// The keys a sweep's grid varies: of its one grid, or of every grid of a list (a union).
export function gridKeysOf(grid) {
  const grids = Array.isArray(grid) ? grid : [grid || {}];
  return [...new Set(grids.flatMap((one) => Object.keys(one || {})))];
}

// The values of the sweep's grid keys for one job: "u=0.364, omega=0".
function pointLabel(spec, gridKeys) {
  if (!spec) return '';
  const keys = gridKeys.length ? gridKeys : ['phi', 'u'];
  return keys.map((key) => `${key}=${spec[key]}`).join(', ');
}

export class StatusView {
  constructor({ onSelectSweep, onPictureJob, tokenInput }) {
    this.onSelectSweep = onSelectSweep;
    this.onPictureJob = onPictureJob;
    this.tokenInput = tokenInput;
    this.selectedSweepId = null;
    this.sweeps = [];
    this.jobs = [];
    this.connection = document.getElementById('connection');
  }

  selectedSweep() {
    return this.sweeps.find((s) => s.id === this.selectedSweepId) || null;
  }

  select(sweepId) {
    this.selectedSweepId = sweepId;
    this.renderSweeps();
    this.onSelectSweep(this.selectedSweep());
    this.refreshJobs();
  }

  // One poll: status (progress, ETA, throughput) and the sweep list (requests).
  async refresh() {
    try {
      const [status, list] = await Promise.all([getJson('/api/v1/status'), getJson('/api/v1/sweeps')]);
      const live = new Map((status.sweeps || []).map((s) => [s.id, s]));
      this.sweeps = (list.sweeps || []).map((s) => ({ ...s, ...(live.get(s.id) || {}), request: s.request }));
      this.sweeps.sort((a, b) => b.created_at - a.created_at);
      this.connection.dataset.state = 'ok';
      this.connection.textContent = `updated ${new Date().toLocaleTimeString()}`;
      const t = status.throughput || {};
      document.getElementById('throughput').textContent =
        `${status.jobs_total} jobs · ${formatNumber(t.steps_per_second)} steps/s · ` +
        `${formatNumber(t.simulated_time_per_second)} time units/s`;
      const first = !this.selectedSweepId && this.sweeps.length > 0;
      if (first || (this.selectedSweepId && !this.selectedSweep())) {
        this.selectedSweepId = this.sweeps.length ? this.sweeps[0].id : null;
        this.renderSweeps();
        this.onSelectSweep(this.selectedSweep());
      } else {
        this.renderSweeps();
      }
      await this.refreshJobs();
    } catch (error) {
      this.connection.dataset.state = 'error';
      this.connection.textContent = `server unreachable: ${error.message}`;
    }
  }

  renderSweeps() {
    const body = document.querySelector('#sweeps-table tbody');
    document.getElementById('sweeps-empty').hidden = this.sweeps.length > 0;
    body.replaceChildren();
    for (const sweep of this.sweeps) {
      const finished = sweepFinished(sweep);
      const eta = finished ? 'done' : sweep.eta_seconds == null ? '—' : formatDuration(sweep.eta_seconds);
      const fraction = sweep.progress ?? (sweep.total_steps ? sweep.done_steps / sweep.total_steps : 0);
      const row = element(
        'tr',
        {
          class: sweep.id === this.selectedSweepId ? 'selected' : '',
          'data-sweep-id': sweep.id,
          onclick: () => this.select(sweep.id),
        },
        element('td', { text: sweep.name }),
        element('td', { class: 'mono', text: sweep.id }),
        element('td', { text: String(sweep.jobs_total) }),
        element('td', {}, stateBadges(sweep.jobs_by_state)),
        element('td', {}, progressBar(fraction, `${(100 * fraction).toFixed(1)} %`)),
        element('td', { class: 'eta', text: eta }),
      );
      const actions = element('td');
      if (!finished) {
        actions.append(
          element('button', {
            type: 'button',
            class: 'small',
            text: 'cancel',
            onclick: (event) => {
              event.stopPropagation();
              this.cancelSweep(sweep);
            },
          }),
        );
      }
      row.append(actions);
      body.append(row);
    }
  }

  async cancelSweep(sweep) {
    if (!window.confirm(`Cancel every queued or running job of "${sweep.name}"?`)) return;
    try {
      await postJson(`/api/v1/sweeps/${sweep.id}/cancel`, { reason: 'cancelled from the dashboard' },
        this.tokenInput.value);
      this.refresh();
    } catch (error) {
      window.alert(`cancel refused: ${error.message}`);
    }
  }

  async refreshJobs() {
    const sweep = this.selectedSweep();
    const section = document.getElementById('jobs-section');
    section.hidden = !sweep;
    if (!sweep) return;
    try {
      const answer = await getJson(`/api/v1/jobs?sweep=${encodeURIComponent(sweep.id)}&limit=500`);
      this.jobs = answer.jobs || [];
    } catch {
      return;
    }
    document.getElementById('jobs-sweep-name').textContent = sweep.name;
    const gridKeys = gridKeysOf(sweep.request?.grid);
    const body = document.querySelector('#jobs-table tbody');
    body.replaceChildren();
    for (const job of this.jobs) {
      const progress = job.progress || {};
      const fraction = progress.fraction ?? (progress.t_end ? progress.time / progress.t_end : 0);
      const attempts = job.failed_attempts ? `${job.attempt} (${job.failed_attempts} failed)` : String(job.attempt);
      body.append(
        element(
          'tr',
          { 'data-job-id': job.id },
          element('td', { class: 'mono', text: job.id }),
          element('td', { text: pointLabel(job.spec, gridKeys) }),
          element('td', { text: String(job.seed) }),
          element('td', {}, element('span', { class: `badge state-${job.state}`, text: job.state })),
          element('td', {}, progressBar(fraction, `${formatNumber(progress.time, 4)} / ${formatNumber(progress.t_end, 4)}`)),
          element('td', { text: attempts }),
          element('td', { class: 'mono', text: job.worker || '' }),
          element('td', { text: `${job.samples_stored} / ${job.samples_expected}` }),
          element('td', { class: 'error-text', text: job.last_error || '' }),
          element('td', {}, element('button', {
            type: 'button',
            class: 'small',
            text: 'picture',
            onclick: () => this.onPictureJob(job.id),
          })),
        ),
      );
    }
  }
}
