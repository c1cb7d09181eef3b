// The frame of every plot panel on the page: title, controls, chart slots, a caption, a
// table and CSV download links; and how a panel says why it has nothing to draw.
import { ApiError, csvUrl, getJson } from './api.js';
import { clearChart } from './charts.js';
import { formatNumber } from './status.js';

export function element(tag, className, text) {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (text !== undefined) node.textContent = text;
  return node;
}

// One plot panel: title, controls, chart slots, a caption and CSV download links.
export class Panel {
  constructor(parent, id, title) {
    this.root = element('article', 'plot-panel');
    this.root.id = `panel-${id}`;
    this.root.append(element('h3', '', title));
    this.controls = element('div', 'controls');
    this.charts = element('div', 'charts');
    this.caption = element('div', 'caption');
    this.table = element('div', 'table-slot');
    this.downloads = element('div', 'downloads');
    this.root.append(this.controls, this.charts, this.caption, this.table, this.downloads);
    parent.append(this.root);
    this.slots = {};
  }

  // Whether the panel has anything to show for this point: the planar cell's panels
  // stand aside for a Couette point (couette.js has its own).
  appliesTo(spec) {
    return !spec || spec.geometry !== 'couette';
  }

  slot(name) {
    if (!this.slots[name]) {
      const node = element('div', 'chart');
      node.dataset.chart = name;
      this.charts.append(node);
      this.slots[name] = node;
    }
    return this.slots[name];
  }

  setDownloads(routes) {
    this.downloads.replaceChildren();
    if (!routes.length) return;
    this.downloads.append('CSV: ');
    routes.forEach(({ label, route }, i) => {
      const link = element('a', 'csv-link', label);
      link.href = csvUrl(route);
      link.download = '';
      link.dataset.route = route;
      if (i) this.downloads.append(' · ');
      this.downloads.append(link);
    });
  }

  setTable(columns, rows) {
    this.table.replaceChildren();
    if (!rows.length) return;
    const table = element('table', 'grid-table compact');
    const head = element('tr');
    for (const column of columns) head.append(element('th', '', column.label));
    table.append(element('thead'));
    table.firstChild.append(head);
    const body = element('tbody');
    for (const row of rows) {
      const tr = element('tr');
      for (const column of columns) tr.append(element('td', '', column.format(row)));
      body.append(tr);
    }
    table.append(body);
    this.table.append(table);
  }

  empty(names, message) {
    for (const name of names) clearChart(name, this.slot(name), message);
    this.caption.textContent = '';
    this.table.replaceChildren();
  }
}

export const withError = (value, error) =>
  value === null || value === undefined ? '—' : error == null ? formatNumber(value, 4) : `${formatNumber(value, 4)} ± ${formatNumber(error, 2)}`;

// A route's answer, or null with the panel told why (404: nothing matches yet).
export async function fetchOrExplain(panel, route, chartNames) {
  try {
    return await getJson(route);
  } catch (error) {
    const why = error instanceof ApiError ? error.message : `cannot reach the server: ${error.message}`;
    panel.empty(chartNames, why);
    return null;
  }
}

export function seedsNote(answer) {
  return `${answer.seeds ?? 0} seeds${answer.in_progress ? ', runs in progress' : ''}`;
}
