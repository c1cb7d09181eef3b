// The paper's plots for a chosen parameter point, each from one aggregate route of
// docs/API.md (and a CSV link to the same route). Figure numbers are DESIGN.md's.
import { POINT_KEYS, getJson, pointQuery } from './api.js';
import { clearChart, joinSeries, joinSeriesWithErrors, lineStyle, pointStyle, referenceStyle, renderChart } from './charts.js';
import { formatNumber } from './status.js';
import { CouetteProfilesPanel, CouetteTracersPanel } from './couette.js';
import { Panel, element, fetchOrExplain, seedsNote, withError } from './panel.js';

// Axis labels in the paper's symbols.
const LABEL = {
  yOverLy: 'y / L\u1d67',
  vxOverU: '\u27e8v\u2093(y)\u27e9 / u',
  dvy2: '\u27e8\u03b4v\u1d67\u00b2\u27e9(y)',
  phi: '\u03c6(y)',
  time: 't',
  delta: '\u27e8\u0394(t)\u27e9\u1d67',
  uMinusUl: 'u \u2212 u\u2097',
  tlOverTs: '(t\u2097 \u2212 t\u209b) / t\u209b',
  tl: 't\u2097',
  u: 'u',
  phiAxis: '\u03c6',
  inverseBn: '1 / b\u2099',
  stress: '\u27e8\u03c3\u2093\u1d67\u27e9\u209c',
  omega: '\u03c9',
  strain: '\u03b3 = x / L\u1d67',
  deltaT: '\u0394T',
  vxOverUt: '\u27e8v\u2093\u27e9\u209c / u',
  dvy2t: '\u27e8\u03b4v\u1d67\u00b2\u27e9\u209c',
  phit: '\u27e8\u03c6\u27e9\u209c',
};

// The other points that differ from `spec` only in `varied` keys (sample_interval aside).
function pointsLike(spec, points, varied) {
  const compared = POINT_KEYS.filter((k) => !varied.includes(k) && k !== 'sample_interval');
  return points.filter((p) => compared.every((k) => p.spec[k] === spec[k]));
}

// Which granular temperature a steady-profile chart shows: the paper's phase-resolved
// ensemble fluctuation (dvy2_phase) where the samples carry it, else dvy2.
function temperatureOf(curve, wanted) {
  return wanted === 'dvy2_phase' && curve.phase_seeds > 0 ? 'dvy2_phase' : 'dvy2';
}

// Profiles at chosen times: Fig. 2 (v_x/u), Fig. 6 (<dv_y^2>), phi(y).
class ProfilesPanel extends Panel {
  constructor(parent) {
    super(parent, 'profiles', 'Profiles at chosen times (Figs. 2, 6)');
    const label = element('label', '', 'times ');
    this.times = element('input');
    this.times.type = 'text';
    this.times.placeholder = 'e.g. 520, 1000, 2000 (default: 2.5, 5, 10, 100 % of the run)';
    this.times.size = 44;
    this.times.addEventListener('change', () => this.onChange && this.onChange());
    label.append(this.times);
    this.controls.append(label);
  }

  async load(spec) {
    const names = ['profiles_vx', 'profiles_dvy2', 'profiles_phi'];
    const route = `/api/v1/curves/profiles?${pointQuery(spec, [], { times: this.times.value.replace(/\s+/g, '') })}`;
    this.setDownloads([{ label: 'profiles', route }]);
    const answer = await fetchOrExplain(this, route, names);
    if (!answer) return false;
    const x = answer.y_over_L_y;
    const curves = answer.curves || [];
    const series = curves.map((c, i) => ({ label: `t = ${formatNumber(c.time, 4)}`, ...lineStyle(i, curves.length, { dashed: true }) }));
    const common = { xLabel: LABEL.yOverLy, routes: [route] };
    renderChart('profiles_vx', this.slot('profiles_vx'), [x, ...curves.map((c) => c.v_x_over_u)], series,
      { ...common, title: `Fig. 2: velocity profile (u = ${answer.u})`, yLabel: answer.u ? LABEL.vxOverU : '\u27e8v\u2093(y)\u27e9' });
    renderChart('profiles_dvy2', this.slot('profiles_dvy2'), [x, ...curves.map((c) => c.dvy2)], series,
      { ...common, title: 'Fig. 6: velocity fluctuations', yLabel: LABEL.dvy2 });
    renderChart('profiles_phi', this.slot('profiles_phi'), [x, ...curves.map((c) => c.phi)], series,
      { ...common, title: 'packing fraction', yLabel: LABEL.phi });
    this.caption.textContent = `${seedsNote(answer)}; L_y = ${answer.L_y}; ${curves.length} sample times`;
    return !!answer.in_progress;
  }
}

// <Delta(t)>_y against t, one curve per u (Fig. 3) or per omega (Fig. 7), log time.
class NonlinearityPanel extends Panel {
  constructor(parent) {
    super(parent, 'nonlinearity', 'Degree of nonlinearity (Figs. 3, 7)');
    const label = element('label', '', 'one curve per ');
    this.vary = element('select');
    this.vary.append(new Option('u (Fig. 3)', 'u'), new Option('\u03c9 (Fig. 7)', 'omega'));
    this.vary.addEventListener('change', () => this.onChange && this.onChange());
    label.append(this.vary);
    this.controls.append(label);
  }

  async load(spec, points, analysis) {
    const vary = this.vary.value;
    const dropped = vary === 'u' ? ['u'] : ['omega', 'vibrated_wall'];
    const route = `/api/v1/curves/nonlinearity?${pointQuery(spec, dropped, { vary: vary === 'u' ? undefined : vary, ...analysis })}`;
    this.setDownloads([{ label: '\u27e8\u0394(t)\u27e9_y', route }]);
    const answer = await fetchOrExplain(this, route, ['nonlinearity']);
    if (!answer) return false;
    const shown = (answer.series || []).filter((s) => s.time && s.time.length);
    const joined = joinSeries(shown.map((s) => [s.time, s.delta]));
    const threshold = answer.threshold ?? 0.05;
    const data = [...joined, joined[0].map(() => threshold)];
    const name = (s) => (vary === 'u' ? `u = ${s.u}` : `\u03c9 = ${s.omega}${s.vibrated_wall && s.vibrated_wall !== 'none' ? ` (${s.vibrated_wall})` : ''}`);
    const series = [...shown.map((s, i) => ({ label: name(s), ...lineStyle(i, shown.length) })),
      { label: `${threshold} (t\u2097)`, ...referenceStyle() }];
    renderChart('nonlinearity', this.slot('nonlinearity'), data, series, {
      title: vary === 'u' ? 'Fig. 3: \u27e8\u0394(t)\u27e9\u1d67, one curve per u' : 'Fig. 7: \u27e8\u0394(t)\u27e9\u1d67, one curve per \u03c9',
      xLabel: LABEL.time, yLabel: LABEL.delta, xLog: true, routes: [route],
    });
    this.caption.textContent = `${seedsNote(answer)}; t\u2097 where \u27e8\u0394\u27e9\u1d67 stays below ${threshold}`;
    this.setTable(
      [{ label: vary, format: (s) => String(s[vary]) }, { label: 'seeds', format: (s) => String(s.seeds) },
        { label: 't_l', format: (s) => (s.t_l == null ? 'not reached' : formatNumber(s.t_l, 4)) }],
      answer.series || []);
    return !!answer.in_progress;
  }
}

// t_l(u) with the Eq. 6 fit, (t_l - t_s)/t_s against u - u_l, log-log (Fig. 4).
class LinearizationPanel extends Panel {
  constructor(parent) {
    super(parent, 'tl', 'Linearization time against u (Fig. 4)');
  }

  async load(spec, points, analysis) {
    const route = `/api/v1/tables/tl?${pointQuery(spec, ['u'], analysis)}`;
    this.setDownloads([{ label: 't_l(u)', route }]);
    const answer = await fetchOrExplain(this, route, ['tl']);
    if (!answer) return false;
    const rows = (answer.rows || []).filter((r) => r.t_l !== null && r.t_l !== undefined);
    const fit = answer.fit;
    const t_s = fit ? fit.t_s : answer.t_s;
    const scaled = t_s !== null && t_s !== undefined && t_s > 0;
    const u_l = fit ? fit.u_l : 0;
    const toY = (t_l) => (scaled ? (t_l - t_s) / t_s : t_l);
    const measured = [rows.map((r) => r.u - u_l), rows.map((r) => toY(r.t_l))];
    const pairs = [measured];
    const series = [{ label: 'measured', ...pointStyle(0) }];
    if (fit) {
      const xs = measured[0].filter((x) => x > 0);
      const lo = Math.min(...xs) / 1.5;
      const hi = Math.max(...xs) * 1.5;
      const fitX = Array.from({ length: 24 }, (_, i) => lo * (hi / lo) ** (i / 23));
      pairs.push([fitX, fitX.map((x) => toY(t_s + fit.A * x ** fit.beta))]);
      series.push({ label: `fit, \u03b2 = ${formatNumber(fit.beta, 3)}`, ...lineStyle(1, 2) });
    }
    renderChart('tl', this.slot('tl'), joinSeries(pairs), series, {
      title: 'Fig. 4: t\u2097 \u2212 t\u209b = A (u \u2212 u\u2097)^\u03b2',
      xLabel: fit ? LABEL.uMinusUl : LABEL.u,
      yLabel: scaled ? LABEL.tlOverTs : LABEL.tl,
      xLog: true, yLog: true, routes: [route],
    });
    const fitText = fit
      ? `\u03b2 = ${withError(fit.beta, fit.beta_error)}, u\u2097 = ${withError(fit.u_l, fit.u_l_error)} (\u2264 ${formatNumber(fit.u_l_upper, 3)} at 1\u03c3), ` +
        `A = ${withError(fit.A, fit.A_error)}, t\u209b = ${formatNumber(fit.t_s, 4)} (${fit.t_s_source}), ${fit.points} points`
      : 'fit: needs 3 values of u whose t\u2097 exceeds t\u209b';
    this.caption.replaceChildren(element('strong', 'fit-text', fitText), element('span', 'muted', ` \u00b7 ${seedsNote(answer)}`));
    this.setTable(
      [{ label: 'u', format: (r) => String(r.u) }, { label: 'seeds', format: (r) => String(r.seeds) },
        { label: 't_l', format: (r) => withError(r.t_l, r.t_l_error) },
        { label: 't_s', format: (r) => formatNumber(r.t_s, 4) },
        { label: 'reached', format: (r) => formatNumber(r.reached_fraction, 2) },
        { label: 'noise floor', format: (r) => formatNumber(r.noise_floor, 2) }],
      answer.rows || []);
    return !!answer.in_progress;
  }
}

// t_l against phi (Fig. 5a) and against 1/b_n, log-log with its slope (Fig. 5b).
class LinearizationFamilyPanel extends Panel {
  constructor(parent) {
    super(parent, 'tl-family', 'Linearization time against \u03c6 and 1/b\u2099 (Fig. 5)');
  }

  async load(spec, points, analysis) {
    const phiRoute = `/api/v1/tables/tl_phi?${pointQuery(spec, ['phi'], analysis)}`;
    const bnRoute = `/api/v1/tables/tl_bn?${pointQuery(spec, ['b_n'], analysis)}`;
    this.setDownloads([{ label: 't_l(\u03c6)', route: phiRoute }, { label: 't_l(b_n)', route: bnRoute }]);
    const [phiAnswer, bnAnswer] = await Promise.all([
      fetchOrExplain(this, phiRoute, ['tl_phi']), fetchOrExplain(this, bnRoute, ['tl_bn'])]);
    const notes = [];
    if (phiAnswer) {
      const rows = phiAnswer.rows || [];
      renderChart('tl_phi', this.slot('tl_phi'), [rows.map((r) => r.phi), rows.map((r) => r.t_l)],
        [{ label: 't\u2097', ...pointStyle(0) }],
        { title: 'Fig. 5a: t\u2097 against \u03c6', xLabel: LABEL.phiAxis, yLabel: LABEL.tl, routes: [phiRoute] });
      notes.push(`t_l(\u03c6): ${rows.length} values of \u03c6`);
    }
    if (bnAnswer) {
      const rows = (bnAnswer.rows || []).slice().sort((a, b) => a.inverse_b_n - b.inverse_b_n);
      const pairs = [[rows.map((r) => r.inverse_b_n), rows.map((r) => r.t_l)]];
      const series = [{ label: 't\u2097', ...pointStyle(0) }];
      const usable = rows.filter((r) => r.t_l > 0);
      if (bnAnswer.slope !== null && bnAnswer.slope !== undefined && usable.length >= 2) {
        // The unweighted log-log line passes through the mean of log x and log y.
        const meanX = usable.reduce((s, r) => s + Math.log(r.inverse_b_n), 0) / usable.length;
        const meanY = usable.reduce((s, r) => s + Math.log(r.t_l), 0) / usable.length;
        const xs = usable.map((r) => r.inverse_b_n);
        pairs.push([xs, xs.map((x) => Math.exp(meanY + bnAnswer.slope * (Math.log(x) - meanX)))]);
        series.push({ label: `slope ${formatNumber(bnAnswer.slope, 3)}`, ...lineStyle(1, 2) });
      }
      renderChart('tl_bn', this.slot('tl_bn'), joinSeries(pairs), series, {
        title: 'Fig. 5b: t\u2097 against 1/b\u2099', xLabel: LABEL.inverseBn, yLabel: LABEL.tl,
        xLog: true, yLog: true, routes: [bnRoute],
      });
      notes.push(`slope of log t_l against log 1/b_n: ${withError(bnAnswer.slope, bnAnswer.slope_error)}`);
    }
    this.caption.textContent = notes.join(' \u00b7 ');
    return !!(phiAnswer?.in_progress || bnAnswer?.in_progress);
  }
}

// <sigma_xy>_t against u (Fig. 10) and against omega for each u (Fig. 11), with sigma_0.
class StressPanel extends Panel {
  constructor(parent) {
    super(parent, 'stress', 'Steady shear stress (Figs. 10, 11)');
  }

  async load(spec, points) {
    const uRoute = `/api/v1/tables/stress?${pointQuery(spec, ['u', 'omega', 'vibrated_wall'], { vary: 'u' })}`;
    // Fig. 11: one curve per u among the known points that differ from this one only
    // in u, omega and the vibrated wall.
    const same = (p) => ['phi', 'b_n', 'L_y', 'aspect', 'mode'].every((k) => p.spec[k] === spec[k]);
    const us = [...new Set(points.filter(same).map((p) => p.spec.u))].filter((u) => u > 0).sort((a, b) => a - b);
    const omegaRoutes = us.map((u) => ({
      u, route: `/api/v1/tables/stress?${pointQuery(spec, ['u', 'omega', 'vibrated_wall'], { vary: 'omega', u })}`,
    }));
    this.setDownloads([{ label: '\u03c3(u)', route: uRoute },
      ...omegaRoutes.map(({ u, route }) => ({ label: `\u03c3(\u03c9), u = ${u}`, route }))]);

    const uAnswer = await fetchOrExplain(this, uRoute, ['stress_u']);
    let inProgress = !!uAnswer?.in_progress;
    let sigma0 = uAnswer?.sigma_0 ?? null;
    if (uAnswer) {
      const rows = uAnswer.rows || [];
      // The wall stress |F_x|/L_x is what the yield runs apply: the one set beside sigma_0;
      // the virial stress (Eq. 4) beside it.
      const data = [rows.map((r) => r.u), rows.map((r) => r.wall_stress), rows.map((r) => r.stress)];
      const series = [
        { label: '\u27e8\u03c3\u2093\u1d67\u27e9\u209c, |F\u2093|/L\u2093 (wall)', ...pointStyle(0), paths: undefined, width: 1.5 },
        { label: '\u27e8\u03c3\u2093\u1d67\u27e9\u209c, virial', ...pointStyle(1), paths: undefined, width: 1 },
      ];
      if (sigma0 !== null) {
        data.push(rows.map(() => sigma0));
        series.push({ label: `\u03c3\u2080 = ${formatNumber(sigma0, 3)}`, ...referenceStyle() });
      }
      renderChart('stress_u', this.slot('stress_u'), data, series, {
        title: 'Fig. 10: \u27e8\u03c3\u2093\u1d67\u27e9\u209c against u', xLabel: LABEL.u, yLabel: LABEL.stress,
        xLog: true, routes: [uRoute],
      });
    }
    const omegaAnswers = await Promise.all(omegaRoutes.map(({ route }) => getJson(route).catch(() => null)));
    const curves = omegaAnswers
      .map((answer, i) => ({ answer, u: omegaRoutes[i].u }))
      .filter(({ answer }) => answer && (answer.rows || []).length > 1);
    if (curves.length) {
      sigma0 = sigma0 ?? curves.find(({ answer }) => answer.sigma_0 !== null)?.answer.sigma_0 ?? null;
      const pairs = curves.map(({ answer }) => [answer.rows.map((r) => r.omega), answer.rows.map((r) => r.wall_stress)]);
      const series = curves.map(({ u }, i) => ({ label: `u = ${u} (|F\u2093|/L\u2093)`, ...pointStyle(i), paths: undefined, width: 1.5 }));
      const joined = joinSeries(pairs);
      if (sigma0 !== null) {
        joined.push(joined[0].map(() => sigma0));
        series.push({ label: `\u03c3\u2080 = ${formatNumber(sigma0, 3)}`, ...referenceStyle() });
      }
      renderChart('stress_omega', this.slot('stress_omega'), joined, series, {
        title: 'Fig. 11: \u27e8\u03c3\u2093\u1d67\u27e9\u209c against \u03c9', xLabel: LABEL.omega, yLabel: LABEL.stress,
        routes: curves.map(({ u }) => omegaRoutes.find((r) => r.u === u).route),
      });
      inProgress = inProgress || curves.some(({ answer }) => answer.in_progress);
    } else {
      clearChart('stress_omega', this.slot('stress_omega'), 'Fig. 11 needs points at several \u03c9 for one u.');
    }
    this.caption.textContent = uAnswer ? `${seedsNote(uAnswer)}; \u03c3\u2080 ${sigma0 === null ? 'not known (no yield runs)' : `= ${formatNumber(sigma0, 4)}`}` : '';
    return inProgress;
  }
}

// Strain against time under constant applied stress, one curve per stress (Fig. 1).
class StrainPanel extends Panel {
  constructor(parent) {
    super(parent, 'strain', 'Yield runs: strain against time (Fig. 1)');
  }

  async load(spec) {
    const dropped = ['u', 'mode', 'stress', 'omega', 'vibrated_wall', 'amplitude'];
    const route = `/api/v1/curves/strain?${pointQuery(spec, dropped)}`;
    this.setDownloads([{ label: '\u03b3(t)', route }]);
    const answer = await fetchOrExplain(this, route, ['strain']);
    if (!answer) return false;
    const shown = (answer.series || []).filter((s) => s.time && s.time.length);
    const series = shown.map((s, i) => ({
      label: `\u03c3\u2093\u1d67 = ${s.stress} (${s.outcome}: ${s.flows_seeds} flow, ${s.stopped_seeds} stopped, ${s.undecided_seeds} undecided)`,
      ...lineStyle(i, shown.length),
    }));
    renderChart('strain', this.slot('strain'), joinSeries(shown.map((s) => [s.time, s.strain])), series, {
      title: 'Fig. 1: \u03b3 = x/L\u1d67 against t', xLabel: LABEL.time, yLabel: LABEL.strain, routes: [route],
    });
    const sigma0 = answer.sigma_0 === null || answer.sigma_0 === undefined ? 'not yet bracketed' : formatNumber(answer.sigma_0, 4);
    const open = answer.open_stresses || [];
    this.caption.textContent = `${seedsNote(answer)}; \u03c3\u2080 = ${sigma0}` +
      (answer.consistent === false ? ' (outcomes not monotonic in the stress)' : '') +
      (open.length ? `; open (undecided): ${open.join(', ')}` : '');
    return !!answer.in_progress;
  }
}

// T_g of the quiescent packing at the point's phi (tables/tg), or null while none is
// served: the dotted line of Fig. 8(a) and of the Delta T plot.
async function glassTransition(spec) {
  const route = `/api/v1/tables/tg?phi=${encodeURIComponent(spec.phi)}`;
  const answer = await getJson(route).catch(() => null);
  if (!answer || !Number.isFinite(answer.T_g)) return null;
  return { T_g: answer.T_g, T_g_error: answer.T_g_error, route };
}

function glassTransitionStyle(glass) {
  return { label: `T_g = ${formatNumber(glass.T_g, 3)} (quiescent, same \u03c6)`, ...referenceStyle() };
}

// Delta T across the cell against omega (Figs. 8, 9).
class TemperaturePanel extends Panel {
  constructor(parent) {
    super(parent, 'delta-t', 'Temperature difference across the cell (Figs. 8, 9)');
  }

  async load(spec) {
    const route = `/api/v1/tables/delta_t?${pointQuery(spec, ['omega', 'vibrated_wall'])}`;
    this.setDownloads([{ label: '\u0394T(\u03c9)', route }]);
    const answer = await fetchOrExplain(this, route, ['delta_t']);
    if (!answer) return false;
    const walls = [...new Set((answer.rows || []).map((r) => r.vibrated_wall))];
    const pairs = walls.map((wall) => {
      const rows = answer.rows.filter((r) => r.vibrated_wall === wall);
      return [rows.map((r) => r.omega), rows.map((r) => r.delta_T)];
    });
    const joined = joinSeries(pairs);
    const series = walls.map((wall, i) => ({ label: `vibrated wall: ${wall}`, ...pointStyle(i), paths: undefined, width: 1.5 }));
    const glass = await glassTransition(spec);
    const routes = [route];
    if (glass) {
      joined.push(joined[0].map(() => glass.T_g));
      series.push(glassTransitionStyle(glass));
      routes.push(glass.route);
    }
    renderChart('delta_t', this.slot('delta_t'), joined, series,
      { title: '\u0394T against \u03c9', xLabel: LABEL.omega, yLabel: LABEL.deltaT, routes });
    const computed = (answer.rows || []).filter((r) => r.delta_T !== null).length;
    const bracket = answer.delta_T_0?.dvy2_phase ?? answer.delta_T_0?.dvy2 ?? null;
    const delta0 = bracket ? `; \u0394T\u2080 in (${formatNumber(bracket.largest_linear, 3)}, ${formatNumber(bracket.smallest_nonlinear, 3)}]` : '';
    const tgNote = glass
      ? `; T_g = ${formatNumber(glass.T_g, 3)} \u00b1 ${formatNumber(glass.T_g_error, 2)} (dotted)`
      : '; no T_g at this \u03c6 yet (tables/tg)';
    this.caption.textContent = `${seedsNote(answer)}; ` + (computed
      ? `\u0394T at ${computed} of ${answer.rows.length} points`
      : 'no \u0394T yet (it needs a steady state and enough bins across the cell)') + delta0 + tgNote;
    return !!answer.in_progress;
  }
}

// The structural relaxation time tau(T) of the quiescent packing at the point's phi and
// its Vogel-Fulcher fit, T_g where the fit reaches 100 tau of the liquid (tables/tg; the
// paper's footnote on T_g).
class GlassPanel extends Panel {
  constructor(parent) {
    super(parent, 'glass', 'Glass transition: \u03c4(T) and the Vogel-Fulcher fit (Fig. 8a, T_g)');
  }

  async load(spec) {
    const route = `/api/v1/tables/tg?phi=${encodeURIComponent(spec.phi)}`;
    this.setDownloads([{ label: '\u03c4(T)', route }]);
    const answer = await fetchOrExplain(this, route, ['tau_t']);
    if (!answer) return false;
    const rows = (answer.rows || []).filter((r) => r.tau !== null);
    const fit = (answer.fits || [])[0] || {};
    const T = rows.map((r) => r.T);
    const data = [T, rows.map((r) => (r.equilibrated ? r.tau : null)), rows.map((r) => (r.equilibrated ? null : r.tau)),
      rows.map((r) => r.tau_self)];
    const series = [
      { label: '\u03c4, C(k\u2080, \u03c4) = 1/e (equilibrated)', ...pointStyle(0), paths: undefined, width: 1.5 },
      { label: '\u03c4, not equilibrated (left out of the fit)', ...pointStyle(1), paths: undefined, width: 1 },
      { label: '\u03c4 of the self part (cage-relative)', ...pointStyle(2), paths: undefined, width: 1 },
    ];
    if (Number.isFinite(fit.T_0)) {
      data.push(T.map((t) => (t > fit.T_0 ? fit.tau_0 * Math.exp(fit.A / (t - fit.T_0)) : null)));
      series.push({ label: `Vogel-Fulcher: \u03c4\u2080 = ${formatNumber(fit.tau_0, 3)}, A = ${formatNumber(fit.A, 3)}, T\u2080 = ${formatNumber(fit.T_0, 3)}`, ...lineStyle(0, 1), stroke: '#555' });
    }
    renderChart('tau_t', this.slot('tau_t'), data, series, {
      title: '\u03c4 against T', xLabel: 'T = \u27e8\u03b4v\u1d67\u00b2\u27e9', yLabel: '\u03c4', yLog: true, routes: [route],
    });
    this.caption.textContent = `${seedsNote(answer)}; ` + (Number.isFinite(answer.T_g)
      ? `T_g = ${formatNumber(answer.T_g, 3)} \u00b1 ${formatNumber(answer.T_g_error, 2)} (\u03c4 = 100 \u03c4 of the liquid on the fit of ${fit.points} equilibrated temperatures); T\u2080 = ${formatNumber(fit.T_0, 3)} \u00b1 ${formatNumber(fit.T_0_error, 2)}`
      : 'no Vogel-Fulcher fit yet (it needs 4 equilibrated temperatures)');
    return !!answer.in_progress;
  }
}

// Time-averaged steady profiles with one wall vibrated, one curve per omega, with
// error bars over seeds (Fig. 8: top wall, Fig. 9: bottom wall): <dv_y^2>_t, phi, v_x/u.
class SteadyProfilesPanel extends Panel {
  constructor(parent) {
    super(parent, 'steady-profiles', 'Vibrated wall: steady profiles (Figs. 8, 9)');
    const wallLabel = element('label', '', 'vibrated wall ');
    this.wall = element('select');
    this.wall.id = 'steady-wall';
    this.wall.append(new Option('top (Fig. 8)', 'top'), new Option('bottom (Fig. 9)', 'bottom'));
    this.wall.addEventListener('change', () => this.onChange && this.onChange());
    wallLabel.append(this.wall);
    const temperatureLabel = element('label', '', ' temperature ');
    this.temperature = element('select');
    this.temperature.id = 'steady-temperature';
    this.temperature.append(new Option('\u03b4v\u1d67\u00b2 at the same phase (paper)', 'dvy2_phase'),
      new Option('\u03b4v\u1d67\u00b2 over the sample interval', 'dvy2'));
    this.temperature.addEventListener('change', () => this.onChange && this.onChange());
    temperatureLabel.append(this.temperature);
    this.controls.append(wallLabel, temperatureLabel);
  }

  async load(spec) {
    const names = ['steady_dvy2', 'steady_phi', 'steady_vx'];
    const wall = this.wall.value;
    const figure = wall === 'top' ? 8 : 9;
    const route = `/api/v1/curves/steady_profiles?${pointQuery(spec, ['omega', 'vibrated_wall'], { vibrated_wall: wall })}`;
    this.setDownloads([{ label: `steady profiles, ${wall} wall`, route }]);
    const answer = await fetchOrExplain(this, route, names);
    if (!answer) return false;
    const curves = (answer.curves || []).filter((c) => c.omega > 0);
    if (!curves.length) {
      this.empty(names, `No vibrated runs (${wall} wall) at this point yet.`);
      return !!answer.in_progress;
    }
    const series = curves.map((c, i) => ({ label: `\u03c9 = ${c.omega} (${c.seeds} seeds)`, ...lineStyle(i, curves.length) }));
    // glass: T_g, drawn as Fig. 8(a)'s dotted line over the <dv_y^2> profiles.
    const draw = (name, field, title, yLabel, yLog, glass = null) => {
      const { data, errors } = joinSeriesWithErrors(curves.map((c) => {
        const f = typeof field === 'function' ? field(c) : field;
        return [c.y_over_L_y, c[f], c[`${f}_error`]];
      }));
      const routes = [route];
      let drawn = series;
      if (glass) {
        data.push(data[0].map(() => glass.T_g));
        drawn = [...series, glassTransitionStyle(glass)];
        routes.push(glass.route);
      }
      renderChart(name, this.slot(name), data, drawn,
        { title, xLabel: LABEL.yOverLy, yLabel, yLog, errors, routes });
    };
    const wanted = this.temperature.value;
    const shown = temperatureOf(curves[0], wanted);
    const glass = await glassTransition(spec);
    draw('steady_dvy2', (c) => temperatureOf(c, wanted), `Fig. ${figure}a: granular temperature (${shown})`, LABEL.dvy2t, true,
      glass);
    draw('steady_phi', 'phi', `Fig. ${figure}b: packing fraction`, LABEL.phit, false);
    draw('steady_vx', 'v_x_over_u', `Fig. ${figure}c: velocity profile`, LABEL.vxOverUt, false);
    this.caption.textContent = `${seedsNote(answer)}; u = ${curves[0].u}, ${wall} wall vibrated; ` +
      'each seed averaged over t \u2265 t_end / 2, then over seeds; bars: standard error over seeds' +
      (glass ? `; dotted in (a): T_g = ${formatNumber(glass.T_g, 3)} \u00b1 ${formatNumber(glass.T_g_error, 2)} of the quiescent packing` : '');
    return !!answer.in_progress;
  }
}

// Shear bands (Fig. 12): the steady <v_x>_t / u with the top wall vibrated, one chart
// per u among the known points like this one (of any sweep; up to three, the paper's u = 0.727,
// 0.0727, 0.00727), one curve per omega, with error bars over seeds.
class ShearBandPanel extends Panel {
  constructor(parent) {
    super(parent, 'shear-bands', 'Shear bands, top wall vibrated (Fig. 12)');
  }

  async load(spec) {
    const varied = ['u', 'omega', 'vibrated_wall'];
    // Every known point, not only the selected sweep's: vibrated runs are often a sweep
    // of their own.
    const every = await getJson('/api/v1/points').catch(() => ({ points: [] }));
    const vibrated = pointsLike(spec, every.points || [], varied).filter((p) => p.spec.vibrated_wall === 'top' && p.spec.u > 0);
    const us = [...new Set(vibrated.map((p) => p.spec.u))].sort((a, b) => b - a).slice(0, 3);
    const routes = us.map((u) => ({
      u, route: `/api/v1/curves/steady_profiles?${pointQuery(spec, varied, { u, vibrated_wall: 'top' })}`,
    }));
    this.setDownloads(routes.map(({ u, route }) => ({ label: `u = ${u}`, route })));
    for (const name of Object.keys(this.slots)) {
      if (!us.some((u) => `shear_band_${u}` === name)) {
        clearChart(name, this.slots[name], '');
        this.slots[name].remove();
        delete this.slots[name];
      }
    }
    if (!us.length) {
      this.empty(['shear_band'], 'Fig. 12 needs runs with the top wall vibrated at this \u03c6 and geometry.');
      return false;
    }
    const answers = await Promise.all(routes.map(({ route }) => getJson(route).catch(() => null)));
    let inProgress = false;
    let seeds = [];
    answers.forEach((answer, k) => {
      const { u, route } = routes[k];
      const name = `shear_band_${u}`;
      const curves = (answer?.curves || []).filter((c) => c.omega > 0);
      if (!curves.length) {
        clearChart(name, this.slot(name), `u = ${u}: no steady profiles yet.`);
        return;
      }
      const { data, errors } = joinSeriesWithErrors(curves.map((c) => [c.y_over_L_y, c.v_x_over_u, c.v_x_over_u_error]));
      renderChart(name, this.slot(name), data,
        curves.map((c, i) => ({ label: `\u03c9 = ${c.omega}`, ...lineStyle(i, curves.length) })),
        { title: `Fig. 12: u = ${u}`, xLabel: LABEL.yOverLy, yLabel: LABEL.vxOverUt, errors, routes: [route], height: 260 });
      inProgress = inProgress || !!answer.in_progress;
      seeds = seeds.concat(curves.map((c) => c.seeds));
    });
    const fewest = seeds.length ? Math.min(...seeds) : 0;
    const most = seeds.length ? Math.max(...seeds) : 0;
    this.caption.textContent = `${fewest === most ? fewest : `${fewest}\u2013${most}`} seeds per curve` +
      `${inProgress ? ', runs in progress' : ''}; bars: standard error over seeds`;
    return inProgress;
  }
}

// All panels for the selected point; reloads them while their runs are in progress.
export class Plots {
  constructor(container) {
    this.container = container;
    this.analysis = this.analysisControls(container);
    this.panels = [
      new ProfilesPanel(container),
      new NonlinearityPanel(container),
      new LinearizationPanel(container),
      new LinearizationFamilyPanel(container),
      new StressPanel(container),
      new StrainPanel(container),
      new TemperaturePanel(container),
      new GlassPanel(container),
      new SteadyProfilesPanel(container),
      new ShearBandPanel(container),
      new CouetteProfilesPanel(container),
      new CouetteTracersPanel(container),
    ];
    for (const panel of this.panels) panel.onChange = () => this.reload(panel);
    this.spec = null;
    this.points = [];
    this.inProgress = new Map();
    this.loading = null;
    this.pending = false;
    window.shearflowPlots = { loads: 0, spec: null };
  }

  // The t_l options of the routes (threshold, reference window, bins left out at the
  // walls); empty fields take the server's defaults.
  analysisControls(container) {
    const bar = element('div', 'analysis-options');
    bar.append('t\u2097 analysis: ');
    const fields = {};
    for (const [key, label, placeholder] of [
      ['threshold', 'threshold', '0.05'],
      ['reference_fraction', 'reference fraction', '0.25'],
      ['excluded_bins', 'bins excluded at each wall', '1'],
    ]) {
      const wrapper = element('label', '', `${label} `);
      const input = element('input');
      input.type = 'text';
      input.size = 6;
      input.id = `analysis-${key}`;
      input.placeholder = placeholder;
      input.addEventListener('change', () => this.reloadAll());
      wrapper.append(input);
      bar.append(wrapper);
      fields[key] = input;
    }
    container.before(bar);
    return fields;
  }

  analysisOptions() {
    const options = {};
    for (const [key, input] of Object.entries(this.analysis)) {
      if (input.value.trim() !== '') options[key] = input.value.trim();
    }
    return options;
  }

  async show(spec, points) {
    this.spec = spec;
    this.points = points;
    window.shearflowPlots.spec = spec;
    await this.reloadAll();
  }

  async reload(panel) {
    if (!this.spec) return;
    const applies = panel.appliesTo(this.spec);
    panel.root.hidden = !applies;
    if (!applies) {
      this.inProgress.set(panel, false);
      return;
    }
    try {
      this.inProgress.set(panel, await panel.load(this.spec, this.points, this.analysisOptions()));
    } catch (error) {
      panel.caption.textContent = `could not draw: ${error.message}`;
      console.error(error);
    }
  }

  // Reloads every panel; a request that comes while a reload runs makes it run once
  // more afterwards (with the newest point and options), never twice at once.
  async reloadAll() {
    if (!this.spec) return;
    if (this.loading) {
      this.pending = true;
      await this.loading;
      return;
    }
    this.loading = (async () => {
      do {
        this.pending = false;
        await Promise.all(this.panels.map((panel) => this.reload(panel)));
        window.shearflowPlots.loads += 1;
        window.shearflowPlots.lastLoad = Date.now();
      } while (this.pending);
    })();
    try {
      await this.loading;
    } finally {
      this.loading = null;
    }
  }

  // Called on every poll: reloads only while some runs behind the plots go on.
  async refreshIfLive(points) {
    this.points = points;
    if ([...this.inProgress.values()].some(Boolean)) await this.reloadAll();
  }
}
