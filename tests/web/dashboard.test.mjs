// End-to-end test of the dashboard in headless Chromium: a real shearflow-server
// (serving web/public) and a real shearflow-worker; a sweep submitted through the
// form, its progress seen moving, the plots compared with the JSON routes they draw,
// the server's validation messages shown beside the fields, screenshots saved.
//
// Usage: node tests/web/dashboard.test.mjs [--bin-dir build/bin] [--out build/tests/web]
// Installs what is missing: Debian's chromium, and web/'s npm packages (npm ci).
import assert from 'node:assert/strict';
import { execFileSync, spawn } from 'node:child_process';
import { randomBytes } from 'node:crypto';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
const web = join(repo, 'web');
const args = process.argv.slice(2);
const flag = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? resolve(args[i + 1]) : fallback;
};
const binDir = flag('--bin-dir', join(repo, 'build', 'bin'));
const outDir = flag('--out', join(repo, 'build', 'tests', 'web'));
const shotDir = join(outDir, 'screenshots');
const CHROMIUM = '/usr/bin/chromium';

function log(message) {
  console.log(`[dashboard test ${new Date().toISOString().slice(11, 19)}] ${message}`);
}

function asRoot(command, commandArgs) {
  const root = typeof process.getuid === 'function' && process.getuid() === 0;
  execFileSync(root ? command : 'sudo', root ? commandArgs : [command, ...commandArgs], {
    stdio: 'inherit',
    env: { ...process.env, DEBIAN_FRONTEND: 'noninteractive' },
  });
}

// What the test needs, installed when missing: Debian's Chromium (never a
// downloaded browser) and the page's npm packages (uPlot, playwright-core).
function ensureDependencies() {
  if (!existsSync(CHROMIUM)) {
    log('installing Debian chromium');
    asRoot('apt-get', ['update', '-qq']);
    asRoot('apt-get', ['install', '-y', '-qq', 'chromium']);
  }
  const vendored = join(web, 'public', 'vendor', 'uPlot.iife.min.js');
  if (!existsSync(join(web, 'node_modules', 'playwright-core')) || !existsSync(vendored)) {
    log('installing the npm packages of web/ (npm ci)');
    execFileSync('npm', ['ci', '--no-audit', '--no-fund'], { cwd: web, stdio: 'inherit' });
  }
}

// Starts a child process; resolves with it and its first stdout line matching `ready`.
function start(name, command, commandArgs, env, ready) {
  return new Promise((resolvePromise, reject) => {
    const child = spawn(command, commandArgs, { env: { ...process.env, ...env }, stdio: ['ignore', 'pipe', 'pipe'] });
    const output = [];
    const timer = setTimeout(() => reject(new Error(`${name} did not start: ${output.join('')}`)), 20000);
    child.output = output;
    const onData = (chunk) => {
      output.push(chunk.toString());
      const match = ready && ready.exec(output.join(''));
      if (match) {
        clearTimeout(timer);
        resolvePromise({ child, match });
      }
    };
    child.stdout.on('data', onData);
    child.stderr.on('data', (chunk) => output.push(chunk.toString()));
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`${name} exited with ${code}: ${output.join('')}`));
    });
    if (!ready) {
      clearTimeout(timer);
      resolvePromise({ child, match: null });
    }
  });
}

async function stop(child) {
  if (!child || child.exitCode !== null) return;
  const exited = new Promise((r) => child.once('exit', r));
  child.kill('SIGTERM');
  const timer = setTimeout(() => child.kill('SIGKILL'), 10000);
  await exited;
  clearTimeout(timer);
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function waitFor(what, predicate, timeoutMs, everyMs = 250) {
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    const value = await predicate();
    if (value) return value;
    if (Date.now() > deadline) throw new Error(`timed out waiting for ${what}`);
    await sleep(everyMs);
  }
}

// Values as the chart holds them: non-finite numbers are gaps (null).
const asPlotted = (values) => values.map((v) => (v === null || v === undefined || !Number.isFinite(v) ? null : v));

function assertClose(actual, expected, what) {
  assert.equal(actual.length, expected.length, `${what}: ${actual.length} values, expected ${expected.length}`);
  actual.forEach((a, i) => {
    const e = expected[i];
    if (e === null) assert.equal(a, null, `${what}[${i}] = ${a}, expected a gap`);
    else assert.ok(a !== null && Math.abs(a - e) <= 1e-9 * Math.max(1, Math.abs(e)), `${what}[${i}] = ${a}, expected ${e}`);
  });
}

async function main() {
  ensureDependencies();
  const require = createRequire(join(web, 'package.json'));
  const { chromium } = require('playwright-core');
  mkdirSync(shotDir, { recursive: true });
  const scratch = mkdtempSync(join(tmpdir(), 'shearflow-web-test-'));
  const adminToken = randomBytes(16).toString('hex');
  const workerToken = randomBytes(16).toString('hex');
  const tokens = { SHEARFLOW_ADMIN_TOKEN: adminToken, SHEARFLOW_WORKER_TOKEN: workerToken };
  let server;
  let worker;
  let browser;
  const pageErrors = [];
  try {
    server = await start('shearflow-server', join(binDir, 'shearflow-server'),
      ['--db', join(scratch, 'dashboard.db'), '--listen', '127.0.0.1:0', '--web-root', join(web, 'public'),
        '--lease-seconds', '20'],
      tokens, /listening on (http:\/\/127\.0\.0\.1:\d+)/);
    const base = server.match[1];
    log(`server at ${base}`);
    const api = async (path, options = {}) => {
      const response = await fetch(base + path, options);
      const text = await response.text();
      return { status: response.status, type: response.headers.get('content-type'), text, json: () => JSON.parse(text) };
    };
    worker = await start('shearflow-worker', join(binDir, 'shearflow-worker'),
      ['--server', base, '--spool', join(scratch, 'spool'), '--checkpoint-interval', '0.5', '--upload-interval', '0.5'],
      tokens, null);

    // A fresh profile (playwright passes it as --user-data-dir), and no network but loopback.
    browser = await chromium.launchPersistentContext(join(scratch, 'chromium-profile'), {
      executablePath: CHROMIUM,
      headless: true,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
        '--disable-background-networking', '--disable-component-update', '--disable-sync'],
      viewport: { width: 1400, height: 1000 },
    });
    const page = await browser.newPage();
    page.on('pageerror', (error) => pageErrors.push(error.message));
    await page.goto(`${base}/`);
    await page.waitForSelector('#spec-rows tr[data-key="phi"]');
    assert.equal(await page.evaluate(() => typeof window.uPlot), 'function', 'uPlot is served from vendor/');

    // --- The form: the server's validation messages beside the fields they name.
    const submitAndReadAnswer = async () => {
      const answer = page.waitForResponse((r) => r.url().endsWith('/api/v1/sweeps') && r.request().method() === 'POST');
      await page.click('#submit-button');
      const response = await answer;
      return { status: response.status(), body: await response.json() };
    };
    const errorBeside = (field) => page.textContent(`[data-error-for="${field}"]`);
    await page.fill('#admin-token', 'not-the-token');
    await page.fill('#sweep-name', 'web test');
    await page.fill('#base-phi', '0.9');
    await page.fill('#base-L_y', '12');
    await page.fill('#base-aspect', '1');
    await page.fill('#base-t_end', '6000');
    await page.fill('#base-sample_interval', '10');
    await page.fill('#grid-u', '0.3, 0.5, 0.7');
    await page.fill('#sweep-seeds', '2');
    let refused = await submitAndReadAnswer();
    assert.equal(refused.status, 401);
    assert.equal(await errorBeside('token'), refused.body.error.message, 'a wrong token is reported beside the token field');

    await page.fill('#admin-token', adminToken);
    await page.fill('#base-phi', '1.5');
    refused = await submitAndReadAnswer();
    assert.equal(refused.status, 400);
    assert.match(refused.body.error.message, /'phi'/);
    assert.equal(await errorBeside('base.phi'), refused.body.error.message, "the server's message is beside base phi");
    assert.equal(await page.getAttribute('#base-phi', 'aria-invalid'), 'true');
    await page.locator('#submit-section').screenshot({ path: join(shotDir, 'form-error-phi.png') });

    await page.fill('#base-phi', '0.9');
    await page.fill('#grid-u', '0.3, fast');
    refused = await submitAndReadAnswer();
    assert.equal(refused.status, 400);
    assert.equal(await errorBeside('grid.u'), refused.body.error.message, "the server's message is beside the u grid");
    assert.equal(await errorBeside('base.phi'), '', 'the earlier message is gone');

    await page.fill('#base-t_end', '-5');
    await page.fill('#grid-u', '0.3, 0.5, 0.7');
    refused = await submitAndReadAnswer();
    assert.equal(refused.status, 400);
    assert.equal(await errorBeside('base.t_end'), refused.body.error.message, "the server's message is beside t_end");
    log(`validation messages shown beside phi, grid u, t_end and the token`);

    // --- A real sweep through the form; its progress must move while it runs.
    await page.fill('#base-t_end', '6000');
    const accepted = await submitAndReadAnswer();
    assert.equal(accepted.status, 201, JSON.stringify(accepted.body));
    const sweepId = accepted.body.sweep_id;
    assert.equal(accepted.body.jobs, 6);
    assert.equal(await page.evaluate(() => localStorage.getItem('shearflow.adminToken')), adminToken,
      'the token is kept in localStorage');
    // Yield runs for Fig. 1, submitted over the API, run after the form's sweep.
    const yieldSweep = await api('/api/v1/sweeps', {
      method: 'POST',
      headers: { Authorization: `Bearer ${adminToken}`, 'Content-Type': 'application/json' },
      body: JSON.stringify({
        name: 'web test yield',
        base: { phi: 0.9, L_y: 12, aspect: 1, t_end: 300, sample_interval: 5, mode: 'stress' },
        grid: { stress: [0.0005, 0.02] },
        seeds: 1,
      }),
    });
    assert.equal(yieldSweep.status, 201, yieldSweep.text);
    // Vibrated runs for Figs. 8, 9 (u = 0.5, either wall) and 12 (u = 0.3 and 0.5, top
    // wall), two seeds each so that the bars have an error to show.
    const vibrated = { phi: 0.9, L_y: 12, aspect: 1, t_end: 300, sample_interval: 10 };
    const vibratedJobs = [];
    for (const [name, base, grid] of [
      ['web test vibrated', { ...vibrated, u: 0.5 }, { omega: [0.5, 2], vibrated_wall: ['top', 'bottom'] }],
      // A union of grids (each omega its own), as the paper's files give each point its t_end.
      ['web test bands', { ...vibrated, u: 0.3, vibrated_wall: 'top' }, [{ omega: [0.5] }, { omega: [2] }]],
    ]) {
      const answer = await api('/api/v1/sweeps', {
        method: 'POST',
        headers: { Authorization: `Bearer ${adminToken}`, 'Content-Type': 'application/json' },
        body: JSON.stringify({ name, base, grid, seeds: 2 }),
      });
      assert.equal(answer.status, 201, answer.text);
      vibratedJobs.push(answer.json().jobs);
    }
    // Glass-protocol runs for tau(T) and T_g at the same phi (a tiny box, hot enough that
    // tau stays well under a third of the equilibration time): two seeds, five
    // temperatures, so that tables/tg has its Vogel-Fulcher fit and T_g.
    const glassSweep = await api('/api/v1/sweeps', {
      method: 'POST',
      headers: { Authorization: `Bearer ${adminToken}`, 'Content-Type': 'application/json' },
      body: JSON.stringify({
        name: 'web test glass',
        base: { protocol: 'glass', phi: 0.9, L_y: 10, aspect: 1, dt: 0.04, sample_interval: 2,
          temperatures: [0.02, 0.014, 0.01, 0.007, 0.005], temperature_interval: 400, equilibration_time: 100,
          t_end: 2000 },
        seeds: 2,
      }),
    });
    assert.equal(glassSweep.status, 201, glassSweep.text);
    const expectedJobs = 8 + vibratedJobs.reduce((a, b) => a + b, 0) + glassSweep.json().jobs;

    const seen = { progress: [], etas: new Set(), running: false, workers: new Set() };
    const loadsAtSubmit = await page.evaluate(() => window.shearflowPlots.loads);
    let midShot = false;
    const row = `#sweeps-table tr[data-sweep-id="${sweepId}"]`;
    await page.waitForSelector(row);
    await waitFor('the sweep to finish in the page', async () => {
      const snapshot = await page.evaluate(({ row }) => {
        const sweep = document.querySelector(row);
        const jobs = [...document.querySelectorAll('#jobs-table tbody tr')];
        return {
          progress: sweep ? Number(sweep.querySelector('[data-progress]').dataset.progress) : null,
          eta: sweep ? sweep.querySelector('.eta').textContent : '',
          states: sweep ? sweep.querySelector('.badges').textContent : '',
          running: jobs.filter((r) => r.textContent.includes('running')).length,
          workers: jobs.map((r) => r.children[6].textContent).filter(Boolean),
          jobRows: jobs.length,
        };
      }, { row });
      if (snapshot.progress !== null && seen.progress.at(-1) !== snapshot.progress) seen.progress.push(snapshot.progress);
      seen.etas.add(snapshot.eta);
      if (snapshot.running) seen.running = true;
      snapshot.workers.forEach((w) => seen.workers.add(w));
      if (!midShot && snapshot.progress > 0.2 && snapshot.progress < 0.8) {
        midShot = true;
        await page.evaluate(() => window.scrollTo(0, 0));
        await page.screenshot({ path: join(shotDir, 'status-running.png') });
      }
      return snapshot.states.includes('6 completed') && snapshot.jobRows === 6;
    }, 120000, 200);
    log(`progress seen: ${seen.progress.map((p) => p.toFixed(3)).join(' ')}; ETAs: ${[...seen.etas].join(' | ')}`);
    const intermediate = seen.progress.filter((p) => p > 0 && p < 1);
    assert.ok(intermediate.length >= 1 && seen.progress.length >= 3, `progress moved from 0 through intermediate values to 1: ${seen.progress}`);
    for (let i = 1; i < seen.progress.length; ++i) {
      assert.ok(seen.progress[i] >= seen.progress[i - 1] - 1e-9, `progress never goes back: ${seen.progress}`);
    }
    assert.equal(seen.progress.at(-1), 1);
    assert.ok(seen.running, 'a running job was shown');
    assert.ok(seen.workers.size >= 1, 'the worker of a job was shown');
    assert.ok([...seen.etas].some((eta) => /\d+ (s|min|h)|< 1 s/.test(eta)), `an ETA was shown: ${[...seen.etas]}`);
    assert.ok([...seen.etas].includes('done'));
    const loadsWhileRunning = (await page.evaluate(() => window.shearflowPlots.loads)) - loadsAtSubmit;
    assert.ok(loadsWhileRunning >= 2, `the plots reloaded while the sweep ran (${loadsWhileRunning} times)`);

    await waitFor('the yield and vibrated runs to finish', async () => {
      const status = (await api('/api/v1/status')).json();
      return status.jobs_by_state.completed === expectedJobs;
    }, 180000, 500);

    // No more simulations: the Couette job below is uploaded by the test itself.
    await stop(worker.child);

    // --- The plots of the point u = 0.5, with threshold 0.2 (a tiny cell is noisy).
    const points = (await api(`/api/v1/points?sweep=${sweepId}`)).json().points;
    const point = points.find((p) => p.spec.u === 0.5);
    assert.ok(point, 'the point u = 0.5 is listed');
    const loadsBefore = await page.evaluate(() => window.shearflowPlots.loads);
    await page.fill('#analysis-threshold', '0.2');
    await page.selectOption('#point-select', point.key);
    await page.dispatchEvent('#analysis-threshold', 'change');
    await waitFor('the plots to reload', () => page.evaluate(
      ({ before, key }) => window.shearflowPlots.loads > before && !window.shearflowDashboard.plots.loading &&
        document.getElementById('point-select').value === key, { before: loadsBefore, key: point.key }), 30000);
    await sleep(300);

    const chart = (name) => page.evaluate((n) => {
      const entry = window.shearflowCharts[n];
      if (!entry) return null;
      return { routes: entry.routes, labels: entry.chart.series.map((s) => s.label), data: entry.chart.data };
    }, name);
    const routeJson = async (route) => {
      const answer = await api(route);
      assert.equal(answer.status, 200, `${route}: ${answer.text}`);
      return answer.json();
    };

    // Figs. 2 and 6: one series per sample time, values as served.
    for (const [name, field] of [['profiles_vx', 'v_x_over_u'], ['profiles_dvy2', 'dvy2'], ['profiles_phi', 'phi']]) {
      const plotted = await chart(name);
      assert.ok(plotted, `chart ${name} exists`);
      const served = await routeJson(plotted.routes[0]);
      assert.match(plotted.routes[0], /u=0\.5/);
      assert.ok(served.curves.length >= 2);
      assert.equal(plotted.data.length, served.curves.length + 1, `${name}: one series per time`);
      assertClose(plotted.data[0], served.y_over_L_y, `${name} x`);
      served.curves.forEach((curve, i) => assertClose(plotted.data[i + 1], asPlotted(curve[field]), `${name} t=${curve.time}`));
    }

    // Fig. 3: one <Delta(t)>_y curve per u, and the threshold line.
    const nonlinearity = await chart('nonlinearity');
    const servedDelta = await routeJson(nonlinearity.routes[0]);
    assert.match(nonlinearity.routes[0], /threshold=0\.2/);
    const deltaSeries = servedDelta.series.filter((s) => s.time.length);
    assert.equal(deltaSeries.length, 3, 'three values of u');
    assert.equal(nonlinearity.data.length, deltaSeries.length + 2, 'x, one series per u, the threshold line');
    deltaSeries.forEach((series, i) => {
      const plottedAtTimes = series.time.map((t) => nonlinearity.data[i + 1][nonlinearity.data[0].indexOf(t)]);
      assertClose(plottedAtTimes, asPlotted(series.delta), `Delta u=${series.u}`);
    });
    assert.ok(nonlinearity.data.at(-1).every((v) => v === 0.2), 'the threshold line is at 0.2');

    // Fig. 4: t_l(u) points (and the fit when the server has one).
    const tl = await chart('tl');
    const servedTl = await routeJson(tl.routes[0]);
    const reached = servedTl.rows.filter((r) => r.t_l !== null);
    const ts = servedTl.fit ? servedTl.fit.t_s : servedTl.t_s;
    const scaled = ts !== null && ts > 0;
    const u_l = servedTl.fit ? servedTl.fit.u_l : 0;
    const expected = reached.map((r) => [r.u - u_l, scaled ? (r.t_l - ts) / ts : r.t_l]).filter(([x, y]) => x > 0 && y > 0);
    const measured = tl.data[0].map((x, i) => [x, tl.data[1][i]]).filter(([, y]) => y !== null);
    assert.equal(measured.length, expected.length, `t_l points: ${JSON.stringify(measured)} vs ${JSON.stringify(expected)}`);
    measured.forEach(([x, y], i) => assertClose([x, y], expected[i], 't_l point'));
    const caption = await page.textContent('#panel-tl .caption');
    if (servedTl.fit) {
      assert.equal(tl.data.length, 3, 'points and the fitted power law');
      assert.ok(caption.includes(`\u03b2 = ${Number(servedTl.fit.beta.toPrecision(4))}`), `beta printed: ${caption}`);
      log(`t_l fit: beta = ${servedTl.fit.beta}, u_l = ${servedTl.fit.u_l}`);
    } else {
      assert.match(caption, /needs 3 values of u/);
      log('t_l fit: the server has none for this tiny sweep');
    }

    // Fig. 10: <sigma_xy>_t against u.
    const stress = await chart('stress_u');
    const servedStress = await routeJson(stress.routes[0]);
    assertClose(stress.data[0], servedStress.rows.map((r) => r.u), 'stress u');
    assertClose(stress.data[1], asPlotted(servedStress.rows.map((r) => r.wall_stress)), 'wall stress');
    assertClose(stress.data[2], asPlotted(servedStress.rows.map((r) => r.stress)), 'virial stress');

    // Fig. 1: strain against time, one curve per applied stress.
    const strain = await chart('strain');
    assert.ok(strain, 'the strain chart exists');
    const servedStrain = await routeJson(strain.routes[0]);
    assert.equal(servedStrain.series.length, 2);
    assert.equal(strain.data.length, 3, 'one strain curve per applied stress');
    servedStrain.series.forEach((series, i) => {
      const plotted = series.time.map((t) => strain.data[i + 1][strain.data[0].indexOf(t)]);
      assertClose(plotted, asPlotted(series.strain), `strain sigma=${series.stress}`);
    });

    // Fig. 5a: t_l against phi (one phi here).
    const tlPhi = await chart('tl_phi');
    const servedTlPhi = await routeJson(tlPhi.routes[0]);
    assertClose(tlPhi.data[0], servedTlPhi.rows.map((r) => r.phi), 't_l(phi) x');
    assertClose(tlPhi.data[1], asPlotted(servedTlPhi.rows.map((r) => r.t_l)), 't_l(phi)');

    // Figs. 8 and 9: the steady profiles of each vibrated wall, one curve per omega, with
    // the served standard errors as bars.
    const assertCurvesWithErrors = (plotted, curves, field, what) => {
      // Fig. 8(a) and 9(a) end with T_g's dotted line (no bars) once tables/tg has it.
      const extra = plotted.labels.at(-1).startsWith('T_g = ') ? 1 : 0;
      assert.equal(plotted.data.length, curves.length + 1 + extra, `${what}: one series per omega`);
      assert.equal(plotted.errors.length, curves.length + extra, `${what}: one set of bars per omega`);
      curves.forEach((curve, i) => {
        const f = typeof field === 'function' ? field(curve) : field;
        const at = curve.y_over_L_y.map((y) => plotted.data[0].indexOf(y));
        assert.ok(at.every((j) => j >= 0), `${what}: every bin centre of omega=${curve.omega} is on the x axis`);
        assertClose(at.map((j) => plotted.data[i + 1][j]), asPlotted(curve[f]), `${what} omega=${curve.omega}`);
        assertClose(at.map((j) => plotted.errors[i][j]), asPlotted(curve[`${f}_error`]), `${what} errors omega=${curve.omega}`);
      });
    };
    const chartWithErrors = (name) => page.evaluate((n) => {
      const entry = window.shearflowCharts[n];
      if (!entry) return null;
      return { routes: entry.routes, labels: entry.chart.series.map((s) => s.label), data: entry.chart.data, errors: entry.errors };
    }, name);
    for (const wall of ['top', 'bottom']) {
      const before = await page.evaluate(() => window.shearflowPlots.loads);
      await page.selectOption('#steady-wall', wall);
      await waitFor(`the ${wall}-wall steady profiles`, async () => {
        const plotted = await chartWithErrors('steady_vx');
        return plotted && plotted.routes[0].includes(`vibrated_wall=${wall}`);
      }, 20000);
      assert.ok((await page.evaluate(() => window.shearflowPlots.loads)) >= before);
      const route = (await chartWithErrors('steady_vx')).routes[0];
      const served = (await routeJson(route)).curves.filter((c) => c.omega > 0);
      assert.equal(served.length, 2, `two omegas with the ${wall} wall vibrated`);
      assert.ok(served.every((c) => c.seeds === 2 && c.v_x_over_u_error.some((e) => e > 0)), 'two seeds: nonzero errors');
      const temperature = (c) => (c.phase_seeds > 0 ? 'dvy2_phase' : 'dvy2');
      for (const [name, field] of [['steady_vx', 'v_x_over_u'], ['steady_phi', 'phi'], ['steady_dvy2', temperature]]) {
        const plotted = await chartWithErrors(name);
        assert.equal(plotted.routes[0], route, `${name} draws the route it links`);
        assertCurvesWithErrors(plotted, served, field, `Fig. ${wall === 'top' ? 8 : 9} ${name}`);
      }
      await page.locator('#panel-steady-profiles').screenshot({ path: join(shotDir, `panel-steady-profiles-${wall}.png`) });
    }
    log('Figs. 8 and 9: the steady profiles of both vibrated walls drawn with their errors');

    // Fig. 12: one chart per u with the top wall vibrated, curves per omega with bars.
    for (const u of [0.5, 0.3]) {
      const plotted = await chartWithErrors(`shear_band_${u}`);
      assert.ok(plotted, `the Fig. 12 chart of u = ${u} exists`);
      assert.match(plotted.routes[0], new RegExp(`u=${u}(&|$)`));
      const served = (await routeJson(plotted.routes[0])).curves.filter((c) => c.omega > 0);
      assert.ok(served.every((c) => c.point.vibrated_wall === 'top' && c.u === u), 'top wall vibrated, this u');
      assertCurvesWithErrors(plotted, served, 'v_x_over_u', `Fig. 12 u=${u}`);
    }
    log('Fig. 12: v_x/u at u = 0.5 and 0.3 with their errors');

    // tau(T) of the quiescent packing at this phi with its Vogel-Fulcher fit, and T_g.
    const tauChart = await chart('tau_t');
    assert.ok(tauChart, 'the tau(T) chart exists');
    assert.equal(tauChart.routes[0], '/api/v1/tables/tg?phi=0.9');
    const servedTg = await routeJson(tauChart.routes[0]);
    const fit = servedTg.fits[0];
    assert.ok(fit && fit.points >= 4 && Number.isFinite(servedTg.T_g), `a fit and T_g are served: ${JSON.stringify(fit)}`);
    const tauRows = servedTg.rows.filter((r) => r.tau !== null);
    assert.equal(tauRows.length, 5, 'five temperatures');
    assert.equal(tauChart.data.length, 5, 'x, tau equilibrated, tau not equilibrated, tau_self, the fit');
    assertClose(tauChart.data[0], tauRows.map((r) => r.T), 'tau(T) x');
    assertClose(tauChart.data[1], asPlotted(tauRows.map((r) => (r.equilibrated ? r.tau : null))), 'tau equilibrated');
    assertClose(tauChart.data[2], asPlotted(tauRows.map((r) => (r.equilibrated ? null : r.tau))), 'tau not equilibrated');
    assertClose(tauChart.data[3], asPlotted(tauRows.map((r) => r.tau_self)), 'tau_self');
    assertClose(tauChart.data[4], tauRows.map((r) => fit.tau_0 * Math.exp(fit.A / (r.T - fit.T_0))),
      'the Vogel-Fulcher curve tau_0 exp[A / (T - T_0)] of the served fit');
    assert.match(tauChart.labels.at(-1), /Vogel-Fulcher/);
    const shown = (x) => (Math.abs(x) < 1e-3 ? x.toExponential(2) : String(Number(x.toPrecision(3))));
    const glassCaption = await page.textContent('#panel-glass .caption');
    assert.ok(glassCaption.includes(`T_g = ${shown(servedTg.T_g)}`), `T_g printed: ${glassCaption}`);

    // T_g as the dotted line of the Delta T plot, beside Delta T_0 in its caption, and of
    // Fig. 8(a) over the <dv_y^2> profiles.
    const deltaT = await chart('delta_t');
    assert.ok(deltaT.routes.includes('/api/v1/tables/tg?phi=0.9'), `the Delta T plot draws tables/tg: ${deltaT.routes}`);
    assert.match(deltaT.labels.at(-1), /^T_g = /);
    assert.ok(deltaT.data.at(-1).every((v) => v === servedTg.T_g), 'the Delta T plot draws T_g as a constant line');
    const servedDeltaT = await routeJson(deltaT.routes[0]);
    const deltaCaption = await page.textContent('#panel-delta-t .caption');
    assert.ok(deltaCaption.includes(`T_g = ${shown(servedTg.T_g)}`), `T_g in the Delta T caption: ${deltaCaption}`);
    if (servedDeltaT.delta_T_0?.dvy2_phase ?? servedDeltaT.delta_T_0?.dvy2) {
      assert.match(deltaCaption, /\u0394T\u2080 in \(.*\]; T_g = /, `T_g beside Delta T_0: ${deltaCaption}`);
    }
    await page.selectOption('#steady-wall', 'top');
    const fig8a = await waitFor('Fig. 8(a) with the top wall', async () => {
      const plotted = await chartWithErrors('steady_dvy2');
      return plotted && plotted.routes[0].includes('vibrated_wall=top') ? plotted : null;
    }, 20000);
    assert.equal(fig8a.routes[1], '/api/v1/tables/tg?phi=0.9');
    assert.match(fig8a.labels.at(-1), /^T_g = /);
    assert.ok(fig8a.data.at(-1).every((v) => v === servedTg.T_g), 'Fig. 8(a) draws T_g as a constant line');
    assert.equal(fig8a.errors.at(-1), null, 'the T_g line has no bars');
    await page.locator('#panel-glass').screenshot({ path: join(shotDir, 'panel-glass.png') });
    await page.locator('#panel-delta-t').screenshot({ path: join(shotDir, 'panel-delta-t.png') });
    log(`tau(T): 5 temperatures, Vogel-Fulcher T_0 = ${fit.T_0}, T_g = ${servedTg.T_g} drawn in the Delta T plot and Fig. 8(a)`);

    // Every table behind a plot downloads as CSV with a header row.
    const links = await page.$$eval('a.csv-link', (as) => as.map((a) => a.href));
    assert.ok(links.length >= 8, `CSV links: ${links.length}`);
    for (const href of links) {
      const answer = await api(href.slice(base.length));
      if (answer.status === 404) continue;  // e.g. no vibrated runs for Delta T
      assert.equal(answer.status, 200, `${href}: ${answer.text}`);
      assert.match(answer.type, /text\/csv/, href);
      assert.ok(answer.text.split('\n')[0].includes(','), `${href} has a header row`);
    }
    const profilesCsv = (await api(links.find((h) => h.includes('/curves/profiles')).slice(base.length))).text;
    assert.ok(profilesCsv.startsWith('time,seeds,y_over_L_y,v_x_over_u'), profilesCsv.slice(0, 80));
    log(`${links.length} CSV links answer`);

    // --- The configuration picture of a job with a checkpoint.
    const jobs = (await api(`/api/v1/jobs?sweep=${sweepId}`)).json().jobs;
    let pictured = null;
    for (const job of jobs) {
      if ((await api(`/api/v1/jobs/${job.id}`)).json().checkpoint) {
        pictured = job.id;
        break;
      }
    }
    assert.ok(pictured, 'some job has a checkpoint');
    await page.click(`#jobs-table tr[data-job-id="${pictured}"] button`);
    await waitFor('the configuration picture', () => page.evaluate(
      (id) => window.shearflowConfiguration && window.shearflowConfiguration.job_id === id, pictured), 10000);
    const drawn = await page.evaluate(() => window.shearflowConfiguration);
    const configuration = (await api(`/api/v1/jobs/${pictured}/configuration`)).json();
    const roles = configuration.particles.role;
    assert.equal(drawn.particles, roles.length);
    assert.equal(drawn.drawn + drawn.outside, roles.length, 'every disk drawn or counted as escaped');
    assert.equal(drawn.walls, roles.filter((r) => r !== 'bulk').length, 'the wall disks are marked');
    assert.ok(roles.includes('top_wall') && roles.includes('bottom_wall'));
    log(`configuration of ${pictured}: ${drawn.drawn} disks drawn, ${drawn.walls} in the walls`);

    // Screenshots for a person to look at.
    await page.locator('#configuration-section').screenshot({ path: join(shotDir, 'configuration.png') });
    for (const id of ['profiles', 'nonlinearity', 'tl', 'tl-family', 'stress', 'strain', 'shear-bands']) {
      await page.locator(`#panel-${id}`).screenshot({ path: join(shotDir, `panel-${id}.png`) });
    }
    await page.screenshot({ path: join(shotDir, 'dashboard.png'), fullPage: true });
    // --- The Couette cell (Figs. 13, 14): a sweep of two seeds whose samples the test
    // uploads as a worker would, with a known profile v_theta = Omega R_1 exp(-(r - R_1) / xi)
    // from rotation 20 on (xi = 3 and 4), and two tracers turning slowly near the outer ring.
    const couette = { geometry: 'couette', phi: 0.845, R_1: 10, R_2: 25, Omega: 0.01, bin_height: 1, dt: 0.01,
      sample_interval: 100, t_end: 50400 };
    const couetteSweep = await api('/api/v1/sweeps', {
      method: 'POST',
      headers: { Authorization: `Bearer ${adminToken}`, 'Content-Type': 'application/json' },
      body: JSON.stringify({ name: 'web test couette', base: couette, seeds: 2 }),
    });
    assert.equal(couetteSweep.status, 201, couetteSweep.text);
    const couetteSweepId = couetteSweep.json().sweep_id;
    const workerPost = (path, body) => api(path, {
      method: 'POST',
      headers: { Authorization: `Bearer ${workerToken}`, 'Content-Type': 'application/json' },
      body: JSON.stringify(body),
    });
    const couetteSample = (seed, index) => {
      const time = couette.sample_interval * (index + 1);
      const rotations = couette.Omega * time / (2 * Math.PI);
      const bins = Array.from({ length: 15 }, (_, b) => b + 0.5);
      const xi = seed === 1 ? 3 : 4;
      const ringSpeed = couette.Omega * couette.R_1;
      return {
        index, step: 10000 * (index + 1), time, bin_height: 1, v_x: [], v_y: [], dvy2: [],
        phi: bins.map(() => 0.845),
        v_theta: bins.map((d) => (rotations >= 20 ? ringSpeed * Math.exp(-d / xi) : ringSpeed)),
        v_r: bins.map(() => 0), dv_theta2: bins.map((d) => 1e-4 * seed * Math.exp(-d / 5)),
        torque_inner: 1e-3, torque_outer: -1e-3, rotations,
        tracers: [23, 24].flatMap((r) => [r * Math.cos(0.2 * rotations), r * Math.sin(0.2 * rotations)]),
        shear_stress: 0, shear_stress_kinetic: 0, shear_stress_conservative: 0, shear_stress_damping: 0,
        wall_stress_top: 0, wall_stress_bottom: 0, top_wall_displacement: 0, strain: 0,
        kinetic_energy: 1e-5, potential_energy: 1e-6, contact_number: 3,
      };
    };
    let couetteCheckpointed = null;
    for (;;) {
      const lease = await workerPost('/api/v1/leases', { worker: 'web-test:couette' });
      if (lease.status === 204) break;
      assert.equal(lease.status, 200, lease.text);
      const grant = lease.json();
      const samples = Array.from({ length: 504 }, (_, i) => couetteSample(grant.spec.seed, i));
      const stored = await workerPost(`/api/v1/jobs/${grant.job_id}/samples`, { attempt: grant.attempt, samples });
      assert.equal(stored.status, 200, stored.text);
      if (grant.spec.seed === 1) {
        // Seed 1's job gets a real checkpoint of its trajectory: the core's first sample
        // interval (`shearflow run`, t_end = one sample interval), uploaded as a worker would.
        const runDir = join(scratch, 'couette-run');
        const specFile = join(scratch, 'couette-spec.json');
        writeFileSync(specFile, JSON.stringify({ ...grant.spec, t_end: couette.sample_interval }));
        execFileSync(join(binDir, 'shearflow'), ['run', '--spec', specFile, '--out', runDir], { stdio: 'ignore' });
        const checkpoint = await api(`/api/v1/jobs/${grant.job_id}/checkpoint?attempt=${grant.attempt}`, {
          method: 'PUT',
          headers: { Authorization: `Bearer ${workerToken}`, 'Content-Type': 'application/octet-stream' },
          body: readFileSync(join(runDir, 'checkpoint.bin')),
        });
        assert.equal(checkpoint.status, 200, checkpoint.text);
        assert.equal(checkpoint.json().stored, true);
        couetteCheckpointed = grant.job_id;
      }
      assert.equal((await workerPost(`/api/v1/jobs/${grant.job_id}/complete`, { attempt: grant.attempt })).status, 200);
    }
    assert.ok(couetteCheckpointed, 'seed 1 of the Couette sweep has a checkpoint');
    const couettePoint = (await api(`/api/v1/points?sweep=${couetteSweepId}`)).json().points[0];
    assert.equal(couettePoint.spec.geometry, 'couette');
    await page.click(`#sweeps-table tr[data-sweep-id="${couetteSweepId}"]`);
    await waitFor('the Couette panels', () => page.evaluate(() => {
      const frames = window.shearflowCouetteFrames;
      return !!window.shearflowCharts.couette_v_theta && frames && frames.frames.length === 3;
    }), 30000);
    assert.ok(await page.isHidden('#panel-profiles'), 'the planar panels stand aside for a Couette point');
    assert.ok(await page.isVisible('#panel-couette-profiles'));

    // Fig. 14: one curve per rotation window against r - R_1, with the served errors.
    const v = await chartWithErrors('couette_v_theta');
    const servedCouette = await routeJson(v.routes[0]);
    assert.equal(servedCouette.windows.length, 2, 'the windows 20-80 and 60-80');
    assert.ok(servedCouette.windows.every((w) => w.seeds === 2));
    for (const [name, field] of [['couette_v_theta', 'v_theta_over_ring'], ['couette_dv_theta2', 'dv_theta2']]) {
      const plotted = await chartWithErrors(name);
      assert.equal(plotted.routes[0], v.routes[0]);
      assertClose(plotted.data[0], servedCouette.distance, `${name} x`);
      assert.equal(plotted.data.length, 3, `${name}: one series per window`);
      servedCouette.windows.forEach((w, i) => {
        assertClose(plotted.data[i + 1], asPlotted(w[field]), `${name} ${w.from_rotation}-${w.to_rotation}`);
        assertClose(plotted.errors[i], asPlotted(w[`${field}_error`]), `${name} errors ${w.from_rotation}-${w.to_rotation}`);
      });
    }
    // The band width of the known profile: xi ln 10 for xi = 3 and 4 (2 % for the
    // interpolation between bin centres), printed in the panel's table.
    const band = servedCouette.windows[0].band_width;
    assert.ok(Math.abs(band - 3.5 * Math.log(10)) < 0.02 * 3.5 * Math.log(10), `band width ${band}`);
    const couetteTable = await page.textContent('#panel-couette-profiles .table-slot');
    assert.ok(couetteTable.includes(String(Number(band.toPrecision(4)))), `band width shown: ${couetteTable}`);

    // Fig. 13: the tracers at 2, 6 and 19 rotations where the service puts them.
    const frames = await page.evaluate(() => window.shearflowCouetteFrames);
    const servedTracers = await routeJson(frames.route);
    const series = servedTracers.series.find((s) => s.job_id === frames.job_id);
    assert.ok(series, 'the pictured seed is served');
    assert.deepEqual(frames.frames.map((f) => f.asked_rotations), [2, 6, 19]);
    frames.frames.forEach((frame, i) => {
      const snapshot = series.snapshots[i];
      assert.equal(frame.rotations, snapshot.rotations);
      assertClose(frame.tracers, snapshot.tracers, `tracers at ${snapshot.asked_rotations} rotations`);
      assert.equal(frame.drawn, 2, 'both tracers drawn');
      // Drawn at the served position: the pixel's radius from the centre over the canvas
      // radius is r / (1.08 R_2) (the frame's scale).
      const [x, y] = frame.pixels[1];
      const radius = Math.hypot(x - frame.size / 2, y - frame.size / 2) / frame.scale;
      assert.ok(Math.abs(radius - 24) < 1e-6, `tracer 1 drawn at radius ${radius}`);
    });
    // Fig. 13's disks: seed 1's latest configuration in every picture, every served disk
    // drawn, the rings told from the bulk, the tracers' disks circled, and the inner ring
    // turned from the checkpoint's rotations to the picture's.
    assert.equal(frames.job_id, couetteCheckpointed, 'the pictured seed is the checkpointed one');
    const servedConfiguration = await routeJson(frames.configuration_route);
    assert.equal(servedConfiguration.job_id, couetteCheckpointed);
    assert.equal(servedConfiguration.geometry, 'couette');
    const jobConfiguration = (await api(`/api/v1/jobs/${couetteCheckpointed}/configuration`)).json();
    assert.deepEqual(jobConfiguration.particles, servedConfiguration.particles, 'the job route serves the same disks');
    const servedRoles = servedConfiguration.particles.role;
    const roleCount = (role) => servedRoles.filter((r) => r === role).length;
    assert.ok(roleCount('inner_ring') > 0 && roleCount('outer_ring') > 0 && roleCount('bulk') > 0);
    assert.ok(servedConfiguration.tracers.length >= 2, 'the served configuration names its tracers');
    frames.frames.forEach((frame) => {
      const drawnDisks = frame.configuration;
      assert.ok(drawnDisks, `disks drawn at ${frame.asked_rotations} rotations`);
      assert.equal(drawnDisks.drawn, servedRoles.length, 'every served disk drawn');
      assert.equal(drawnDisks.inner_ring, roleCount('inner_ring'));
      assert.equal(drawnDisks.outer_ring, roleCount('outer_ring'));
      assert.equal(drawnDisks.bulk, roleCount('bulk'));
      assert.equal(drawnDisks.tracer_disks, servedConfiguration.tracers.length);
      assert.ok(Math.abs(drawnDisks.turn - 2 * Math.PI * (frame.rotations - servedConfiguration.rotations)) < 1e-9,
        `inner ring turned by ${drawnDisks.turn}`);
    });
    const couetteCsv = (await api(`${frames.configuration_route}&format=csv`)).text.trim().split('\n');
    assert.equal(couetteCsv[0], 'job_id,seed,step,rotations,id,role,tracer,x,y,d,v_x,v_y');
    assert.equal(couetteCsv.length, servedRoles.length + 1, 'one CSV row per disk');

    // The job's own configuration picture (jobs table) draws the annulus too.
    await page.evaluate((id) => window.shearflowDashboard.configuration.show(id), couetteCheckpointed);
    await waitFor('the Couette configuration picture', () => page.evaluate(
      (id) => window.shearflowConfiguration && window.shearflowConfiguration.job_id === id, couetteCheckpointed), 10000);
    const annulus = await page.evaluate(() => window.shearflowConfiguration);
    assert.ok(annulus.annulus, 'drawn as an annulus');
    assert.equal(annulus.drawn, servedRoles.length);
    assert.equal(annulus.walls, roleCount('inner_ring') + roleCount('outer_ring'));
    assert.equal(annulus.tracers, servedConfiguration.tracers.length);
    await page.locator('#configuration-section').screenshot({ path: join(shotDir, 'configuration-couette.png') });
    await page.locator('#panel-couette-profiles').screenshot({ path: join(shotDir, 'panel-couette-profiles.png') });
    await page.locator('#panel-couette-tracers').screenshot({ path: join(shotDir, 'panel-couette-tracers.png') });
    log(`Couette: Fig. 14 with 2 windows (band width ${band.toFixed(3)}), Fig. 13 at 2, 6, 19 rotations over ${servedRoles.length} disks`);

    assert.deepEqual(pageErrors, [], 'no script errors in the page');
    log(`passed; screenshots in ${shotDir}`);
  } finally {
    if (browser) await browser.close();
    await stop(worker?.child);
    await stop(server?.child);
    if (server) writeFileSync(join(outDir, 'server.log'), server.child.output.join(''));
    if (worker) writeFileSync(join(outDir, 'worker.log'), worker.child.output.join(''));
    rmSync(scratch, { recursive: true, force: true });
  }
}

main().catch((error) => {
  console.error(`[dashboard test] FAILED: ${error.stack || error}`);
  process.exit(1);
});
