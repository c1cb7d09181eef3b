// A thin layer over uPlot (served from vendor/): one chart per name, updated in
// place while its series stay the same, and kept in window.shearflowCharts so that a
// person (or the browser test) can read what each chart holds.
/* global uPlot */

export const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b',
  '#e377c2', '#7f7f7f', '#bcbd22'];
const DASHES = [[6, 4], [2, 3], [8, 3, 2, 3], [], [12, 4], [1, 2]];

window.shearflowCharts = window.shearflowCharts || {};

// Line style of series i: a colour, and for curves at successive times the paper's
// dashed, dotted, dot-dashed, ..., solid sequence.
export function lineStyle(i, count, { dashed = false } = {}) {
  const style = { stroke: PALETTE[i % PALETTE.length], width: 2 };
  if (dashed) style.dash = i === count - 1 ? [] : DASHES[i % DASHES.length];
  return style;
}

// Scatter series: points only, no line.
export function pointStyle(i) {
  return {
    stroke: PALETTE[i % PALETTE.length],
    width: 0,
    paths: () => null,
    points: { show: true, size: 8, width: 2, fill: PALETTE[i % PALETTE.length] },
  };
}

// A horizontal reference line (0.05 for t_l, sigma_0) as a grey dotted series.
export function referenceStyle() {
  return { stroke: '#555', width: 1.5, dash: [2, 4], points: { show: false } };
}

function positiveOrNull(values) {
  return values.map((v) => (v === null || v === undefined || !(v > 0) ? null : v));
}

function finiteOrNull(values) {
  return values.map((v) => (v === null || v === undefined || !Number.isFinite(v) ? null : v));
}

// Tick labels of a linear axis with as many decimals as the tick spacing needs.
function linearValues(u, splits) {
  const step = splits.length > 1 ? Math.abs(splits[1] - splits[0]) : Math.abs(splits[0]) || 1;
  const largest = Math.max(...splits.map((v) => Math.abs(v)));
  if (largest >= 1e5 || (largest > 0 && largest < 1e-3)) {
    const digits = Math.max(0, Math.min(6, Math.ceil(Math.log10(largest / step))));
    return splits.map((v) => (v === 0 ? '0' : v.toExponential(digits)));
  }
  const decimals = Math.max(0, Math.min(10, Math.ceil(-Math.log10(step) - 1e-9)));
  return splits.map((v) => v.toFixed(decimals));
}

function logValues(u, splits) {
  return splits.map((v) => (v == null ? '' : v >= 1e4 || v < 1e-2 ? v.toExponential(0) : String(+v.toPrecision(3))));
}

// Which log-axis ticks get a label: every decade, then 2 and 5, then the rest, each
// only where it keeps its distance from the labels already chosen.
function logFilter(u, splits, axisIndex) {
  const scale = u.axes[axisIndex].scale;
  const minGap = axisIndex === 0 ? 42 : 20;
  const position = splits.map((v) => u.valToPos(v, scale));
  const mantissa = splits.map((v) => Math.round(v / 10 ** Math.floor(Math.log10(v) + 1e-9)));
  const kept = splits.map(() => false);
  for (const group of [[1], [2, 5], [3, 4, 6, 7, 8, 9]]) {
    splits.forEach((v, i) => {
      if (kept[i] || !group.includes(mantissa[i])) return;
      const clear = kept.every((k, j) => !k || Math.abs(position[j] - position[i]) >= minGap);
      if (clear || group[0] === 1) kept[i] = true;
    });
  }
  return splits.map((v, i) => (kept[i] ? v : null));
}

function axis(label, log) {
  return {
    label,
    labelSize: 22,
    size: 60,
    grid: { stroke: '#e6e6e6', width: 1 },
    ticks: { stroke: '#bbb', width: 1 },
    values: log ? logValues : linearValues,
    ...(log ? { filter: logFilter } : {}),
  };
}

// A uPlot plugin that draws error bars: for series i with errors[i] (aligned with x),
// a vertical bar from y - e to y + e with caps, in the series' colour. `holder.errors`
// is read at every draw, so updating it and calling setData redraws the bars.
function errorBarsPlugin(holder) {
  const CAP = 3;
  return {
    hooks: {
      draw: (u) => {
        const { ctx } = u;
        const { left, top, width, height } = u.bbox;
        ctx.save();
        ctx.beginPath();
        ctx.rect(left, top, width, height);
        ctx.clip();
        holder.errors.forEach((errors, i) => {
          const s = u.series[i + 1];
          if (!errors || !s || !s.show) return;
          ctx.strokeStyle = typeof s.stroke === 'function' ? s.stroke(u, i + 1) : s.stroke;
          ctx.lineWidth = 1.2 * devicePixelRatio;
          ctx.setLineDash([]);
          ctx.beginPath();
          u.data[0].forEach((x, j) => {
            const y = u.data[i + 1][j];
            const e = errors[j];
            if (y === null || y === undefined || e === null || e === undefined || !(e > 0)) return;
            const cx = u.valToPos(x, 'x', true);
            const hiY = y + e;
            const loY = u.scales.y.distr === 3 && !(y - e > 0) ? u.scales.y.min : y - e;
            const hi = u.valToPos(hiY, 'y', true);
            const lo = u.valToPos(loY, 'y', true);
            ctx.moveTo(cx, lo);
            ctx.lineTo(cx, hi);
            ctx.moveTo(cx - CAP * devicePixelRatio, hi);
            ctx.lineTo(cx + CAP * devicePixelRatio, hi);
            ctx.moveTo(cx - CAP * devicePixelRatio, lo);
            ctx.lineTo(cx + CAP * devicePixelRatio, lo);
          });
          ctx.stroke();
        });
        ctx.restore();
      },
    },
  };
}

// The y range that holds every bar (uPlot fits only the values themselves).
function rangeWithErrors(holder, yLog) {
  return (u, dataMin, dataMax) => {
    let lo = dataMin;
    let hi = dataMax;
    holder.errors.forEach((errors, i) => {
      if (!errors) return;
      (u.data[i + 1] || []).forEach((y, j) => {
        const e = errors[j];
        if (y === null || y === undefined || !(e > 0)) return;
        hi = Math.max(hi, y + e);
        if (!yLog || y - e > 0) lo = Math.min(lo, y - e);
      });
    });
    if (lo === null || hi === null) return [dataMin, dataMax];
    return uPlot.rangeNum(lo, hi, 0.1, true);
  };
}

// Draws (or updates) chart `name` inside `container`.
//   data: [x, y1, y2, ...] aligned arrays; series: [{label, ...style}] for y1, y2, ...
//   options: {title, xLabel, yLabel, xLog, yLog, routes, height,
//             errors: [e1 | null, e2 | null, ...] standard errors aligned with x, drawn as bars}
export function renderChart(name, container, data, series, options) {
  const xLog = !!options.xLog;
  const yLog = !!options.yLog;
  // On a log x axis, points at x <= 0 cannot be placed: they are left out.
  const keep = data[0].map((x) => Number.isFinite(x) && (!xLog || x > 0));
  const clean = data.map((values, i) => {
    const kept = values.filter((_, j) => keep[j]);
    return i === 0 ? kept : yLog ? positiveOrNull(kept) : finiteOrNull(kept);
  });
  const errors = series.map((_, i) => {
    const e = options.errors && options.errors[i];
    return e ? finiteOrNull(e.filter((_, j) => keep[j])) : null;
  });
  const withBars = errors.some(Boolean);
  const labels = series.map((s) => s.label).join('\u0000');
  const existing = window.shearflowCharts[name];
  if (existing && existing.labels === labels && existing.container === container &&
      existing.xLog === xLog && existing.yLog === yLog && existing.withBars === withBars) {
    existing.holder.errors = errors;
    existing.errors = errors;
    existing.chart.setData(clean);
    existing.routes = options.routes || [];
    return existing.chart;
  }
  if (existing) existing.chart.destroy();
  container.replaceChildren();
  const width = Math.max(320, container.clientWidth || 480);
  const holder = { errors };
  const chart = new uPlot(
    {
      title: options.title,
      width,
      height: options.height || 300,
      scales: {
        x: { time: false, distr: xLog ? 3 : 1 },
        y: { distr: yLog ? 3 : 1, ...(withBars && !yLog ? { range: rangeWithErrors(holder, yLog) } : {}) },
      },
      plugins: withBars ? [errorBarsPlugin(holder)] : [],
      axes: [axis(options.xLabel, xLog), axis(options.yLabel, yLog)],
      series: [{ label: options.xLabel }, ...series.map((s) => ({ spanGaps: true, ...s }))],
      legend: { live: true },
      cursor: { drag: { x: true, y: true } },
    },
    clean,
    container,
  );
  window.shearflowCharts[name] = {
    chart, labels, container, xLog, yLog, withBars, holder, errors, routes: options.routes || [],
  };
  return chart;
}

// Removes chart `name` (its data no longer exists) and leaves `message` in its place.
export function clearChart(name, container, message) {
  const existing = window.shearflowCharts[name];
  if (existing) existing.chart.destroy();
  delete window.shearflowCharts[name];
  container.replaceChildren();
  const note = document.createElement('p');
  note.className = 'muted chart-note';
  note.textContent = message;
  container.append(note);
}

// Joins series sampled at different x into one aligned table (uPlot.join), each
// [x[], y[]] pair sorted by x.
export function joinSeries(pairs) {
  if (pairs.length === 0) return [[]];
  const tables = pairs.map(([xs, ys]) => {
    const order = xs.map((_, i) => i).sort((a, b) => xs[a] - xs[b]);
    return [order.map((i) => xs[i]), order.map((i) => ys[i])];
  });
  return uPlot.join(tables);
}

// The same for [x[], y[], error[]] triples: {data: [x, y1, y2, ...], errors: [e1, e2, ...]},
// the errors aligned with the joined x (null where a series has no point).
export function joinSeriesWithErrors(triples) {
  if (triples.length === 0) return { data: [[]], errors: [] };
  const tables = triples.map(([xs, ys, es]) => {
    const order = xs.map((_, i) => i).sort((a, b) => xs[a] - xs[b]);
    return [order.map((i) => xs[i]), order.map((i) => ys[i]), order.map((i) => (es ? es[i] : null))];
  });
  const joined = uPlot.join(tables);
  const data = [joined[0]];
  const errors = [];
  for (let i = 0; i < triples.length; ++i) {
    data.push(joined[1 + 2 * i]);
    errors.push(joined[2 + 2 * i].map((e) => (e === undefined ? null : e)));
  }
  return { data, errors };
}

// Keeps charts as wide as their panels.
window.addEventListener('resize', () => {
  for (const entry of Object.values(window.shearflowCharts)) {
    const width = Math.max(320, entry.container.clientWidth || 480);
    entry.chart.setSize({ width, height: entry.chart.height });
  }
});
