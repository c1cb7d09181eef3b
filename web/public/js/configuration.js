// The picture of a configuration from a job's latest checkpoint
// (GET /api/v1/jobs/{id}/configuration): disks to scale, walls marked, bulk disks
// coloured by v_x, like the paper's snapshots (Fig. 13).
import { ApiError, getJson } from './api.js';
import { formatNumber } from './status.js';

// A perceptually ordered blue-white-red map for v_x between its extremes.
function colour(fraction) {
  const f = Math.max(0, Math.min(1, fraction));
  const stops = [[49, 54, 149], [116, 173, 209], [245, 245, 245], [244, 109, 67], [165, 0, 38]];
  const position = f * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(position));
  const t = position - i;
  const mix = stops[i].map((c, k) => Math.round(c + t * (stops[i + 1][k] - c)));
  return `rgb(${mix[0]}, ${mix[1]}, ${mix[2]})`;
}

export class ConfigurationView {
  constructor() {
    this.canvas = document.getElementById('configuration-canvas');
    this.colorbar = document.getElementById('configuration-colorbar');
    this.select = document.getElementById('configuration-job');
    this.summary = document.getElementById('configuration-summary');
    this.jobId = null;
    this.failed = false;  // the last job asked for had no picture (yet)
    this.select.addEventListener('change', () => this.show(this.select.value));
    document.getElementById('configuration-refresh').addEventListener('click', () => this.show(this.select.value));
    window.shearflowConfiguration = null;
  }

  // Offers `jobs` in the job list, keeping the current choice.
  setJobs(jobs) {
    const current = this.select.value;
    const ids = jobs.map((j) => j.id);
    const same = ids.length === this.select.options.length && ids.every((id, i) => this.select.options[i].value === id);
    if (!same) {
      this.select.replaceChildren(...jobs.map((job) => {
        const drive = job.spec?.geometry === 'couette' ? `\u03a9=${job.spec.Omega}` : `u=${job.spec?.u}`;
        const label = `${job.id} · seed ${job.seed} · ${drive} · ${job.state}`;
        return new Option(label, job.id);
      }));
      if (ids.includes(current)) this.select.value = current;
    }
  }

  async show(jobId) {
    if (!jobId) return;
    this.jobId = jobId;
    if ([...this.select.options].some((o) => o.value === jobId)) this.select.value = jobId;
    let answer;
    try {
      answer = await getJson(`/api/v1/jobs/${encodeURIComponent(jobId)}/configuration`);
    } catch (error) {
      const context = this.canvas.getContext('2d');
      context.clearRect(0, 0, this.canvas.width, this.canvas.height);
      this.summary.textContent = error instanceof ApiError ? error.message : `cannot reach the server: ${error.message}`;
      window.shearflowConfiguration = { job_id: jobId, drawn: 0, error: this.summary.textContent };
      this.failed = true;
      return;
    }
    this.failed = false;
    this.draw(answer);
  }

  draw(config) {
    if (config.particles.role.some((r) => r === 'inner_ring' || r === 'outer_ring')) {
      this.drawAnnulus(config);
      return;
    }
    const p = config.particles;
    const n = p.x.length;
    // The cell spans the wall particles; bulk disks found outside it (escaped through
    // a wall) are counted, not drawn.
    let yMin = Infinity;
    let yMax = -Infinity;
    for (let i = 0; i < n; ++i) {
      if (p.role[i] === 'bulk') continue;
      yMin = Math.min(yMin, p.y[i] - p.d[i] / 2);
      yMax = Math.max(yMax, p.y[i] + p.d[i] / 2);
    }
    if (!Number.isFinite(yMin)) {
      yMin = 0;
      yMax = config.L_y;
    }
    const inside = (i) => p.role[i] !== 'bulk' || (p.y[i] >= yMin && p.y[i] <= yMax);
    const width = config.box_x;
    const height = yMax - yMin;
    const maxHeight = 560;
    const maxWidth = Math.max(240, (this.canvas.parentElement.clientWidth || 600) - 100);
    const scale = Math.min(maxHeight / height, maxWidth / width);
    const margin = 30;
    this.canvas.width = Math.ceil(width * scale) + 2 * margin;
    this.canvas.height = Math.ceil(height * scale) + 2 * margin;
    const c = this.canvas.getContext('2d');
    c.clearRect(0, 0, this.canvas.width, this.canvas.height);
    const px = (x) => margin + x * scale;
    const py = (y) => margin + (yMax - y) * scale;

    // The cell: walls shaded below y = 0 and above y = L_y.
    c.fillStyle = '#e8e8e8';
    c.fillRect(px(0), py(yMax), width * scale, (yMax - config.L_y) * scale);
    c.fillRect(px(0), py(0), width * scale, (0 - yMin) * scale);
    c.strokeStyle = '#222';
    c.lineWidth = 1;
    c.strokeRect(px(0), py(yMax), width * scale, height * scale);
    c.setLineDash([5, 4]);
    for (const y of [0, config.L_y]) {
      c.beginPath();
      c.moveTo(px(0), py(y));
      c.lineTo(px(width), py(y));
      c.stroke();
    }
    c.setLineDash([]);

    let vMin = Infinity;
    let vMax = -Infinity;
    for (let i = 0; i < n; ++i) {
      if (!inside(i)) continue;
      vMin = Math.min(vMin, p.v_x[i]);
      vMax = Math.max(vMax, p.v_x[i]);
    }
    if (!(vMax > vMin)) vMax = vMin + 1e-12;

    // Disks to scale; a disk crossing x = 0 or L_x is drawn on both sides (periodic x).
    c.save();
    c.beginPath();
    c.rect(px(0), py(yMax), width * scale, height * scale);
    c.clip();
    let drawn = 0;
    let walls = 0;
    let outside = 0;
    for (let i = 0; i < n; ++i) {
      if (!inside(i)) {
        outside += 1;
        continue;
      }
      const x = ((p.x[i] % width) + width) % width;
      const r = p.d[i] / 2;
      const wall = p.role[i] !== 'bulk';
      c.fillStyle = wall ? '#555' : colour((p.v_x[i] - vMin) / (vMax - vMin));
      c.strokeStyle = wall ? '#111' : 'rgba(0, 0, 0, 0.45)';
      c.lineWidth = wall ? 1.2 : 0.6;
      for (const shift of [-width, 0, width]) {
        const cx = x + shift;
        if (cx + r < 0 || cx - r > width) continue;
        c.beginPath();
        c.arc(px(cx), py(p.y[i]), r * scale, 0, 2 * Math.PI);
        c.fill();
        c.stroke();
      }
      drawn += 1;
      if (wall) walls += 1;
    }
    c.restore();

    c.fillStyle = '#111';
    c.font = '12px sans-serif';
    c.fillText(`top wall (${config.particles.role.filter((r) => r === 'top_wall').length} disks)`, px(0), py(yMax) - 8);
    c.fillText(`bottom wall (${config.particles.role.filter((r) => r === 'bottom_wall').length} disks)`, px(0), py(yMin) + 18);

    this.drawColorbar(vMin, vMax);
    this.summary.textContent = `job ${config.job_id} at t = ${formatNumber(config.time, 5)} (step ${config.step}): ` +
      `${n} disks, ${walls} in the walls, L_x = ${formatNumber(config.box_x, 4)}, L_y = ${config.L_y}` +
      (outside ? `; ${outside} bulk disks outside the walls (escaped), not drawn` : '');
    window.shearflowConfiguration = {
      job_id: config.job_id, time: config.time, particles: n, drawn, walls, outside, v_x_range: [vMin, vMax],
    };
  }

  // A Couette configuration: disks to scale about the centre of the rings (the served
  // positions' origin), the rings dark, the bulk coloured by its angular velocity
  // component v_theta, the tracers' disks circled.
  drawAnnulus(config) {
    const p = config.particles;
    const n = p.x.length;
    const cx = 0;
    const cy = 0;
    let reach = 0;
    for (let i = 0; i < n; ++i) reach = Math.max(reach, Math.hypot(p.x[i] - cx, p.y[i] - cy) + p.d[i] / 2);
    const side = 560;
    const margin = 20;
    this.canvas.width = side + 2 * margin;
    this.canvas.height = side + 2 * margin;
    const scale = side / (2 * reach);
    const c = this.canvas.getContext('2d');
    c.clearRect(0, 0, this.canvas.width, this.canvas.height);
    const px = (x) => margin + side / 2 + (x - cx) * scale;
    const py = (y) => margin + side / 2 - (y - cy) * scale;
    const vTheta = (i) => (p.v_y ? (-(p.y[i] - cy) * p.v_x[i] + (p.x[i] - cx) * p.v_y[i]) / Math.max(1e-12, Math.hypot(p.x[i] - cx, p.y[i] - cy)) : 0);
    let vMin = Infinity;
    let vMax = -Infinity;
    for (let i = 0; i < n; ++i) {
      if (p.role[i] !== 'bulk') continue;
      vMin = Math.min(vMin, vTheta(i));
      vMax = Math.max(vMax, vTheta(i));
    }
    if (!(vMax > vMin)) vMax = vMin + 1e-12;
    let walls = 0;
    for (let i = 0; i < n; ++i) {
      const wall = p.role[i] !== 'bulk';
      if (wall) walls += 1;
      // The rings in colours the v_theta map does not use: inner green, outer grey.
      c.fillStyle = wall ? (p.role[i] === 'inner_ring' ? '#2e7d32' : '#555') : p.v_y ? colour((vTheta(i) - vMin) / (vMax - vMin)) : '#cfd8e3';
      c.strokeStyle = wall ? '#111' : 'rgba(0, 0, 0, 0.45)';
      c.lineWidth = wall ? 1 : 0.5;
      c.beginPath();
      c.arc(px(p.x[i]), py(p.y[i]), (p.d[i] / 2) * scale, 0, 2 * Math.PI);
      c.fill();
      c.stroke();
    }
    const tracers = config.tracers || [];
    c.strokeStyle = '#111';
    c.lineWidth = 2.5;
    for (const id of tracers) {
      c.beginPath();
      c.arc(px(p.x[id]), py(p.y[id]), (p.d[id] / 2) * scale + 2, 0, 2 * Math.PI);
      c.stroke();
    }
    if (p.v_y) this.drawColorbar(vMin, vMax, 'v\u03b8');
    this.summary.textContent = `job ${config.job_id} at t = ${formatNumber(config.time, 5)} (step ${config.step}, ` +
      `${formatNumber(config.rotations, 4)} rotations): ${n} disks, ${walls} in the rings (inner: green, outer: grey), ` +
      `${tracers.length} tracers circled; R\u2081 = ${config.R_1}, R\u2082 = ${config.R_2}`;
    window.shearflowConfiguration = {
      job_id: config.job_id, time: config.time, particles: n, drawn: n, walls, outside: 0, annulus: true, tracers: tracers.length,
    };
  }

  drawColorbar(vMin, vMax, name = 'v\u2093') {
    const c = this.colorbar.getContext('2d');
    const h = this.canvas.height;
    this.colorbar.height = h;
    c.clearRect(0, 0, this.colorbar.width, h);
    const top = 30;
    const bottom = h - 30;
    for (let y = top; y <= bottom; ++y) {
      c.fillStyle = colour(1 - (y - top) / (bottom - top));
      c.fillRect(4, y, 16, 1);
    }
    c.strokeStyle = '#222';
    c.strokeRect(4, top, 16, bottom - top);
    c.fillStyle = '#111';
    c.font = '12px sans-serif';
    c.fillText(name, 4, top - 10);
    c.fillText(formatNumber(vMax, 3), 24, top + 8);
    c.fillText(formatNumber(vMin, 3), 24, bottom);
  }
}
