// The dashboard: wires the status tables, the submit form, the plots and the
// configuration picture, and polls the server every POLL_MS.
import { POINT_KEYS, getJson, loadSpecFields } from './api.js';
import { ConfigurationView } from './configuration.js';
import { Plots } from './plots.js';
import { StatusView } from './status.js';
import { SubmitForm } from './submit_form.js';

if (typeof window.uPlot !== 'function') {
  const banner = document.createElement('p');
  banner.className = 'banner';
  banner.textContent = 'The chart library is missing from web/public/vendor/: run scripts/web-setup.sh ' +
    '(npm ci in web/ copies uPlot there), then reload.';
  document.querySelector('main').prepend(banner);
}

const POLL_MS = 2000;
const PLOT_REFRESH_MS = 4000;

const tokenInput = document.getElementById('admin-token');
const pointSelect = document.getElementById('point-select');
const plots = new Plots(document.getElementById('plots'));
const configuration = new ConfigurationView();
let points = [];
let pointsSignature = '';
let lastPlotRefresh = 0;

// The keys whose values differ among the points: what tells them apart.
function varyingKeys(list) {
  return POINT_KEYS.filter((key) => new Set(list.map((p) => JSON.stringify(p.spec[key]))).size > 1);
}

function pointLabel(point, keys) {
  const shown = keys.length ? keys : ['phi', 'u'];
  return `${shown.map((k) => `${k}=${point.spec[k]}`).join(', ')} · ${point.completed}/${point.seeds} seeds done`;
}

function selectedPoint() {
  return points.find((p) => p.key === pointSelect.value) || null;
}

async function refreshPoints(sweep) {
  let answer;
  try {
    answer = await getJson(sweep ? `/api/v1/points?sweep=${encodeURIComponent(sweep.id)}` : '/api/v1/points');
  } catch {
    return false;
  }
  points = answer.points || [];
  const signature = JSON.stringify(points.map((p) => [p.key, p.seeds, p.completed, p.in_progress]));
  const changed = signature !== pointsSignature;
  pointsSignature = signature;
  document.getElementById('plots-empty').hidden = points.length > 0;
  const keys = varyingKeys(points);
  // Ordered by the values that tell the points apart (u, then omega, ...).
  points.sort((a, b) => {
    for (const key of keys) {
      const x = a.spec[key];
      const y = b.spec[key];
      if (x !== y) return typeof x === 'number' && typeof y === 'number' ? x - y : String(x).localeCompare(String(y));
    }
    return 0;
  });
  const current = pointSelect.value;
  pointSelect.replaceChildren(...points.map((p) => new Option(pointLabel(p, keys), p.key)));
  if (points.some((p) => p.key === current)) pointSelect.value = current;
  const point = selectedPoint();
  document.getElementById('point-summary').textContent = point
    ? Object.entries(point.spec).map(([k, v]) => `${k}=${v}`).join(' ')
    : '';
  return changed || current !== pointSelect.value;
}

async function showSelectedPoint() {
  const point = selectedPoint();
  if (point) await plots.show(point.spec, points);
  lastPlotRefresh = Date.now();
  offerJobs();
}

// The configuration picture offers the jobs of the selected point (else of the sweep).
function offerJobs() {
  const point = selectedPoint();
  const jobs = status.jobs.filter((job) => !point || POINT_KEYS.every((k) => JSON.stringify(job.spec?.[k]) === JSON.stringify(point.spec[k])));
  configuration.setJobs(jobs.length ? jobs : status.jobs);
  if (!configuration.jobId || configuration.failed) {
    const withCheckpoint = jobs.find((j) => j.state === 'completed') || jobs.find((j) => j.state === 'running');
    if (withCheckpoint) configuration.show(withCheckpoint.id);
  }
}

const status = new StatusView({
  tokenInput,
  onSelectSweep: async (sweep) => {
    pointsSignature = '';
    if (await refreshPoints(sweep)) await showSelectedPoint();
  },
  onPictureJob: (jobId) => {
    configuration.show(jobId);
    document.getElementById('configuration-section').scrollIntoView({ behavior: 'smooth' });
  },
});

try {
  await loadSpecFields();
} catch (error) {
  const banner = document.createElement('p');
  banner.className = 'banner';
  banner.textContent = `The spec fields could not be read from the server (GET /api/v1/spec/fields): ${error.message}`;
  document.querySelector('main').prepend(banner);
}

// eslint-disable-next-line no-new
new SubmitForm({
  tokenInput,
  onSubmitted: (answer) => {
    status.selectedSweepId = answer.sweep_id;
    poll();
  },
});

pointSelect.addEventListener('change', () => showSelectedPoint());

let polling = false;
async function poll() {
  if (polling) return;
  polling = true;
  try {
    await status.refresh();
    const changed = await refreshPoints(status.selectedSweep());
    if (changed) {
      await showSelectedPoint();
    } else if (Date.now() - lastPlotRefresh > PLOT_REFRESH_MS) {
      lastPlotRefresh = Date.now();
      await plots.refreshIfLive(points);
      offerJobs();
    }
  } finally {
    polling = false;
  }
}

poll();
setInterval(poll, POLL_MS);
window.shearflowDashboard = { status, plots, configuration, poll, points: () => points };
