// The Couette cell's panels: the time-averaged profiles over rotation windows (Fig. 14,
// /api/v1/curves/couette) and the tracers in the annulus at chosen rotations (Fig. 13,
// /api/v1/curves/couette_tracers). Shown when the selected point's geometry is couette.
import { ApiError, getJson, pointQuery } from './api.js';
import { joinSeriesWithErrors, lineStyle, PALETTE, renderChart } from './charts.js';
import { Panel, element, fetchOrExplain, seedsNote, withError } from './panel.js';
import { formatNumber } from './status.js';

export const isCouette = (spec) => spec && spec.geometry === 'couette';

const LABEL = {
  distance: 'r \u2212 R\u2081 (small diameters)',
  vTheta: '\u27e8v\u03b8(r)\u27e9\u209c / \u03a9R\u2081',
  dvTheta2: '\u27e8\u03b4v\u03b8\u00b2\u27e9\u209c(r)',
};

const windowLabel = (w) => `rotations ${formatNumber(w.from_rotation, 4)}\u2013${formatNumber(w.to_rotation, 4)} (${w.seeds} seeds)`;

// Fig. 14: <v_theta>_t / (Omega R_1) and <dv_theta^2>_t against the distance from the
// inner ring, one curve per rotation window, error bars over seeds; the band width.
export class CouetteProfilesPanel extends Panel {
  constructor(parent) {
    super(parent, 'couette-profiles', 'Couette cell: time-averaged profiles (Fig. 14)');
    const label = element('label', '', 'rotation windows ');
    this.windows = element('input');
    this.windows.type = 'text';
    this.windows.id = 'couette-windows';
    this.windows.placeholder = '20-80, 60-80 (the paper\u2019s)';
    this.windows.size = 24;
    this.windows.addEventListener('change', () => this.onChange && this.onChange());
    label.append(this.windows);
    this.controls.append(label);
  }

  appliesTo(spec) {
    return isCouette(spec);
  }

  async load(spec) {
    const names = ['couette_v_theta', 'couette_dv_theta2'];
    const windows = this.windows.value.replace(/\s+/g, '');
    const route = `/api/v1/curves/couette?${pointQuery(spec, [], { Omega: spec.Omega, windows })}`;
    const bandRoute = `/api/v1/tables/couette_band?${pointQuery(spec, ['Omega'], { windows })}`;
    this.setDownloads([{ label: 'profiles', route }, { label: 'band width against \u03a9', route: bandRoute }]);
    const answer = await fetchOrExplain(this, route, names);
    if (!answer) return false;
    const shown = (answer.windows || []).filter((w) => w.seeds > 0);
    if (!shown.length) {
      this.empty(names, `No samples in the windows yet (the runs have reached ${formatNumber(answer.rotations_reached, 3)} rotations).`);
      return !!answer.in_progress;
    }
    const series = shown.map((w, i) => ({ label: windowLabel(w), ...lineStyle(i, shown.length) }));
    const draw = (name, field, title, yLabel, yLog) => {
      const { data, errors } = joinSeriesWithErrors(shown.map((w) => [answer.distance, w[field], w[`${field}_error`]]));
      renderChart(name, this.slot(name), data, series, { title, xLabel: LABEL.distance, yLabel, yLog, errors, routes: [route] });
    };
    draw('couette_v_theta', 'v_theta_over_ring', `Fig. 14: velocity profile (\u03a9 = ${answer.Omega}, R\u2081 = ${answer.R_1})`, LABEL.vTheta, false);
    draw('couette_dv_theta2', 'dv_theta2', 'Fig. 14: velocity fluctuations', LABEL.dvTheta2, true);
    this.caption.textContent = `${seedsNote(answer)}; runs at ${formatNumber(answer.rotations_reached, 3)} rotations; ` +
      `band width: where \u27e8v\u03b8\u27e9\u209c falls to ${answer.band_fraction} \u03a9R\u2081 (each seed's, mean \u00b1 error over seeds); ` +
      `decay length: fit of A exp(\u2212(r \u2212 R\u2081)/\u03be) while \u27e8v\u03b8\u27e9\u209c \u2265 ${answer.fit_floor} \u03a9R\u2081`;
    this.setTable(
      [{ label: 'rotations', format: (w) => `${w.from_rotation}\u2013${w.to_rotation}` },
        { label: 'seeds', format: (w) => String(w.seeds) },
        { label: 'band width', format: (w) => withError(w.band_width, w.band_width_error) },
        { label: 'decay length \u03be', format: (w) => withError(w.decay_length, w.decay_length_error) }],
      answer.windows || []);
    return !!answer.in_progress;
  }
}

// Fig. 13: the annulus at chosen rotations (2, 6, 19 by default), one picture each, for
// one seed: the disks of its job's latest configuration (tables/couette_configuration),
// the rings distinguished from the bulk, and the tracers marked where the samples put
// them then (curves/couette_tracers), with their paths. The service keeps only a job's
// latest checkpoint, so only the rings are drawn as they were at the chosen rotation (the
// inner ring turns rigidly, the outer ring stands still: both exact); the bulk disks are
// those of the latest checkpoint, with the tracers' disks there circled.
export class CouetteTracersPanel extends Panel {
  constructor(parent) {
    super(parent, 'couette-tracers', 'Couette cell: configuration and tracers (Fig. 13)');
    const rotationsLabel = element('label', '', 'rotations ');
    this.rotations = element('input');
    this.rotations.type = 'text';
    this.rotations.id = 'couette-rotations';
    this.rotations.placeholder = '2, 6, 19';
    this.rotations.size = 14;
    this.rotations.addEventListener('change', () => this.onChange && this.onChange());
    rotationsLabel.append(this.rotations);
    const seedLabel = element('label', '', ' seed ');
    this.seed = element('select');
    this.seed.id = 'couette-seed';
    this.seed.addEventListener('change', () => this.onChange && this.onChange());
    seedLabel.append(this.seed);
    this.controls.append(rotationsLabel, seedLabel);
    this.frames = element('div', 'couette-frames');
    this.charts.append(this.frames);
    window.shearflowCouetteFrames = null;
  }

  appliesTo(spec) {
    return isCouette(spec);
  }

  async load(spec) {
    const rotations = this.rotations.value.replace(/\s+/g, '');
    const route = `/api/v1/curves/couette_tracers?${pointQuery(spec, [], { Omega: spec.Omega, rotations })}`;
    const answer = await fetchOrExplain(this, route, []);
    if (!answer) {
      this.setDownloads([{ label: 'tracer positions and paths', route }]);
      this.frames.replaceChildren();
      window.shearflowCouetteFrames = { route, frames: [] };
      return false;
    }
    const series = answer.series || [];
    const current = this.seed.value;
    this.seed.replaceChildren(...series.map((s) => new Option(`${s.seed} (job ${s.job_id})`, s.job_id)));
    if (series.some((s) => s.job_id === current)) this.seed.value = current;
    const chosen = series.find((s) => s.job_id === this.seed.value) || series[0];
    const downloads = [{ label: 'tracer positions and paths', route }];
    // The chosen seed's latest configuration, if its job has stored a checkpoint yet.
    let configuration = null;
    let configurationRoute = null;
    let noConfiguration = '';
    if (chosen) {
      configurationRoute = `/api/v1/tables/couette_configuration?${pointQuery(spec, [], { Omega: spec.Omega, job: chosen.job_id })}`;
      downloads.push({ label: 'configuration (latest checkpoint)', route: configurationRoute });
      try {
        configuration = await getJson(configurationRoute);
      } catch (error) {
        noConfiguration = error instanceof ApiError ? error.message : `cannot reach the server: ${error.message}`;
      }
    }
    this.setDownloads(downloads);
    this.frames.replaceChildren();
    const frames = [];
    if (chosen) {
      for (const snapshot of chosen.snapshots) {
        frames.push(this.drawFrame(answer, chosen, snapshot, configuration));
      }
    }
    const missing = (answer.rotations || []).filter((r) => !chosen || !chosen.snapshots.some((s) => s.asked_rotations === r));
    const disks = configuration
      ? `; disks: the latest checkpoint (${formatNumber(configuration.rotations, 3)} rotations, ${configuration.particles.x.length} disks; ` +
        'inner ring blue, turned to each picture\u2019s rotations; outer ring grey; the tracers\u2019 disks circled)'
      : noConfiguration ? `; no disks: ${noConfiguration}` : '';
    this.caption.textContent = `${seedsNote(answer)}; R\u2081 = ${answer.R_1}, R\u2082 = ${answer.R_2}, \u03a9 = ${answer.Omega}` +
      (chosen ? `; seed ${chosen.seed}: ${chosen.tracers} tracers (dots: where the samples put them), ${formatNumber(chosen.rotations_reached, 3)} rotations run` : '') +
      disks + (missing.length ? `; not reached yet: ${missing.join(', ')} rotations` : '');
    window.shearflowCouetteFrames = { route, configuration_route: configurationRoute, job_id: chosen ? chosen.job_id : null, frames };
    return !!answer.in_progress;
  }

  // One picture: rings, the configuration's disks, the tracers' paths up to the snapshot
  // and their positions then.
  drawFrame(answer, series, snapshot, configuration) {
    const figure = element('figure', 'couette-frame');
    const canvas = element('canvas');
    const size = 340;
    canvas.width = size;
    canvas.height = size;
    const caption = element('figcaption', 'muted', `${formatNumber(snapshot.rotations, 3)} rotations (asked ${snapshot.asked_rotations})`);
    figure.append(canvas, caption);
    this.frames.append(figure);
    const c = canvas.getContext('2d');
    const p = configuration ? configuration.particles : null;
    let reach = 0;
    if (p) for (let i = 0; i < p.x.length; ++i) reach = Math.max(reach, Math.hypot(p.x[i], p.y[i]) + p.d[i] / 2);
    const outer = Math.max(answer.R_2 * 1.08, reach * 1.02);
    const scale = (size / 2 - 8) / outer;
    const px = (x) => size / 2 + x * scale;
    const py = (y) => size / 2 - y * scale;
    // The still outer ring beyond R_2 and the rotating inner ring inside R_1, shaded.
    c.fillStyle = '#e2e2e2';
    c.beginPath();
    c.arc(px(0), py(0), outer * scale, 0, 2 * Math.PI);
    c.arc(px(0), py(0), answer.R_2 * scale, 0, 2 * Math.PI, true);
    c.fill();
    c.fillStyle = '#cfd8e3';
    c.beginPath();
    c.arc(px(0), py(0), answer.R_1 * scale, 0, 2 * Math.PI);
    c.fill();
    let drawnConfiguration = null;
    if (p) drawnConfiguration = this.drawDisks(c, configuration, snapshot, px, py, scale);
    c.strokeStyle = '#222';
    c.lineWidth = 1;
    for (const r of [answer.R_1, answer.R_2]) {
      c.beginPath();
      c.arc(px(0), py(0), r * scale, 0, 2 * Math.PI);
      c.stroke();
    }
    // The inner ring's turn by then: a radius drawn at angle 2 pi rotations.
    const angle = 2 * Math.PI * snapshot.rotations;
    c.strokeStyle = '#4a6fa5';
    c.lineWidth = 2;
    c.beginPath();
    c.moveTo(px(0), py(0));
    c.lineTo(px(answer.R_1 * Math.cos(angle)), py(answer.R_1 * Math.sin(angle)));
    c.stroke();
    let drawn = 0;
    series.paths.forEach((path, k) => {
      const colour = PALETTE[k % PALETTE.length];
      c.strokeStyle = colour;
      c.lineWidth = 1;
      c.beginPath();
      let started = false;
      path.rotations.forEach((r, i) => {
        if (r > snapshot.rotations) return;
        if (started) c.lineTo(px(path.x[i]), py(path.y[i]));
        else c.moveTo(px(path.x[i]), py(path.y[i]));
        started = true;
      });
      c.stroke();
    });
    const positions = snapshot.tracers;
    for (let k = 0; 2 * k + 1 < positions.length; ++k) {
      c.fillStyle = PALETTE[k % PALETTE.length];
      c.strokeStyle = '#111';
      c.lineWidth = 1;
      c.beginPath();
      c.arc(px(positions[2 * k]), py(positions[2 * k + 1]), 4, 0, 2 * Math.PI);
      c.fill();
      c.stroke();
      drawn += 1;
    }
    return {
      asked_rotations: snapshot.asked_rotations,
      rotations: snapshot.rotations,
      tracers: positions.slice(),
      drawn,
      // Where each tracer was drawn, in canvas pixels (centre size / 2, `scale` pixels per
      // small diameter), for a reader (or the test).
      size,
      scale,
      pixels: Array.from({ length: drawn }, (_, k) => [px(positions[2 * k]), py(positions[2 * k + 1])]),
      configuration: drawnConfiguration,
    };
  }

  // The configuration's disks to scale: the bulk light, the inner ring blue (turned by
  // 2 pi (snapshot rotations - configuration rotations) about the centre, as it turns
  // rigidly), the outer ring grey; the tracers' disks circled in their colours.
  drawDisks(c, configuration, snapshot, px, py, scale) {
    const p = configuration.particles;
    const turn = 2 * Math.PI * (snapshot.rotations - configuration.rotations);
    const cos = Math.cos(turn);
    const sin = Math.sin(turn);
    const counts = { bulk: 0, inner_ring: 0, outer_ring: 0 };
    const style = {
      bulk: ['#f4f6f9', 'rgba(0, 0, 0, 0.35)'],
      inner_ring: ['#4a6fa5', '#1d2f4d'],
      outer_ring: ['#777', '#333'],
    };
    let drawn = 0;
    for (let i = 0; i < p.x.length; ++i) {
      const role = p.role[i];
      let x = p.x[i];
      let y = p.y[i];
      if (role === 'inner_ring') [x, y] = [cos * x - sin * y, sin * x + cos * y];
      const [fill, stroke] = style[role] || style.bulk;
      c.fillStyle = fill;
      c.strokeStyle = stroke;
      c.lineWidth = 0.5;
      c.beginPath();
      c.arc(px(x), py(y), (p.d[i] / 2) * scale, 0, 2 * Math.PI);
      c.fill();
      c.stroke();
      counts[role] = (counts[role] || 0) + 1;
      drawn += 1;
    }
    configuration.tracers.forEach((id, k) => {
      c.strokeStyle = PALETTE[k % PALETTE.length];
      c.lineWidth = 2;
      c.beginPath();
      c.arc(px(p.x[id]), py(p.y[id]), (p.d[id] / 2) * scale + 1, 0, 2 * Math.PI);
      c.stroke();
    });
    return {
      job_id: configuration.job_id,
      rotations: configuration.rotations,
      drawn,
      ...counts,
      tracer_disks: configuration.tracers.length,
      turn,
    };
  }
}
