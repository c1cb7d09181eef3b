// The Couette cell's panels: the time-averaged profiles over rotation windows (Fig. 14,
// /api/v1/curves/couette) and the tracers in the annulus at chosen rotations (Fig. 13,
// /api/v1/curves/couette_tracers). Shown when the selected point's geometry is couette.
import { getJson, pointQuery } from './api.js';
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

// Fig. 13: the annulus (inner ring r < R_1 and outer ring r > R_2 shaded) with the
// tracers' paths up to each chosen rotation and their positions then, one picture per
// rotation, for one seed. The tracer positions are the served ones; the particles are not
// drawn (the service keeps only a job's latest configuration, not those at 2, 6, 19).
export class CouetteTracersPanel extends Panel {
  constructor(parent) {
    super(parent, 'couette-tracers', 'Couette cell: tracers (Fig. 13)');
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
    this.setDownloads([{ label: 'tracer positions and paths', route }]);
    const answer = await fetchOrExplain(this, route, []);
    if (!answer) {
      this.frames.replaceChildren();
      window.shearflowCouetteFrames = { route, frames: [] };
      return false;
    }
    const series = answer.series || [];
    const current = this.seed.value;
    this.seed.replaceChildren(...series.map((s) => new Option(`${s.seed} (job ${s.job_id})`, s.job_id)));
    if (series.some((s) => s.job_id === current)) this.seed.value = current;
    const chosen = series.find((s) => s.job_id === this.seed.value) || series[0];
    this.frames.replaceChildren();
    const frames = [];
    if (chosen) {
      for (const snapshot of chosen.snapshots) {
        frames.push(this.drawFrame(answer, chosen, snapshot));
      }
    }
    const missing = (answer.rotations || []).filter((r) => !chosen || !chosen.snapshots.some((s) => s.asked_rotations === r));
    this.caption.textContent = `${seedsNote(answer)}; R\u2081 = ${answer.R_1}, R\u2082 = ${answer.R_2}, \u03a9 = ${answer.Omega}` +
      (chosen ? `; seed ${chosen.seed}: ${chosen.tracers} tracers, ${formatNumber(chosen.rotations_reached, 3)} rotations run` : '') +
      (missing.length ? `; not reached yet: ${missing.join(', ')} rotations` : '');
    window.shearflowCouetteFrames = { route, job_id: chosen ? chosen.job_id : null, frames };
    return !!answer.in_progress;
  }

  // One picture: rings, the tracers' paths up to the snapshot, their positions then.
  drawFrame(answer, series, snapshot) {
    const figure = element('figure', 'couette-frame');
    const canvas = element('canvas');
    const size = 300;
    canvas.width = size;
    canvas.height = size;
    const caption = element('figcaption', 'muted', `${formatNumber(snapshot.rotations, 3)} rotations (asked ${snapshot.asked_rotations})`);
    figure.append(canvas, caption);
    this.frames.append(figure);
    const c = canvas.getContext('2d');
    const outer = answer.R_2 * 1.08;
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
      // Where each tracer was drawn, in canvas pixels, for a reader (or the test).
      pixels: Array.from({ length: drawn }, (_, k) => [px(positions[2 * k]), py(positions[2 * k + 1])]),
    };
  }
}
