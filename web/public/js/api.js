// The server's HTTP API (docs/API.md), seen from the page: same origin, JSON.

export class ApiError extends Error {
  constructor(status, code, message) {
    super(message);
    this.status = status;
    this.code = code;
  }
}

// GETs a JSON route; throws ApiError with the server's error shape on a non-2xx.
export async function getJson(path) {
  const response = await fetch(path, { headers: { Accept: 'application/json' } });
  return readJson(response);
}

// POSTs a JSON body with the admin token.
export async function postJson(path, body, token) {
  const headers = { 'Content-Type': 'application/json', Accept: 'application/json' };
  if (token) headers.Authorization = `Bearer ${token}`;
  const response = await fetch(path, { method: 'POST', headers, body: JSON.stringify(body) });
  return readJson(response);
}

async function readJson(response) {
  const text = await response.text();
  let body = null;
  try {
    body = text ? JSON.parse(text) : null;
  } catch {
    body = null;
  }
  if (!response.ok) {
    const error = body && body.error ? body.error : { code: `http_${response.status}`, message: text };
    throw new ApiError(response.status, error.code, error.message);
  }
  return body;
}

// The spec keys of a parameter point (a spec without seed and t_end), in the order the
// form shows them, with the server's defaults (core/spec.hpp).
export const SPEC_KEYS = [
  { key: 'phi', default: null, kind: 'number', symbol: 'φ' },
  { key: 'u', default: 0, kind: 'number', symbol: 'u' },
  { key: 'b_n', default: 0.0375, kind: 'number', symbol: 'b_n' },
  { key: 'omega', default: 0, kind: 'number', symbol: 'ω' },
  { key: 'vibrated_wall', default: 'none', kind: 'word', words: ['none', 'top', 'bottom'] },
  { key: 'amplitude', default: 0.2, kind: 'number', symbol: 'A' },
  { key: 'mode', default: 'velocity', kind: 'word', words: ['velocity', 'stress'] },
  { key: 'stress', default: 0, kind: 'number', symbol: 'σ_xy' },
  { key: 'L_y', default: 72.7, kind: 'number', symbol: 'L_y' },
  { key: 'aspect', default: 0.25, kind: 'number', symbol: 'L_x/L_y' },
  { key: 'dt', default: 0.01, kind: 'number', symbol: 'Δt' },
  { key: 't_end', default: null, kind: 'number', symbol: 't_end' },
  { key: 'sample_interval', default: 10, kind: 'number' },
  { key: 'bin_height', default: 2.8, kind: 'number' },
  { key: 'protocol', default: 'shear', kind: 'word', words: ['shear', 'shear_wave'] },
  // The Couette cell (geometry couette; the planar keys above then mean nothing).
  { key: 'geometry', default: 'planar', kind: 'word', words: ['planar', 'couette'] },
  { key: 'R_1', default: 5, kind: 'number', symbol: 'R₁' },
  { key: 'R_2', default: 20, kind: 'number', symbol: 'R₂' },
  { key: 'Omega', default: 0, kind: 'number', symbol: 'Ω' },
];
export const POINT_KEYS = SPEC_KEYS.map((k) => k.key).filter((k) => k !== 't_end');

// The query string that selects `spec`'s parameter point, leaving out `dropped` keys
// (the varied key of a family route) and keys at their defaults, plus `extra`.
export function pointQuery(spec, dropped = [], extra = {}) {
  const params = new URLSearchParams();
  for (const { key, default: fallback } of SPEC_KEYS) {
    if (key === 't_end' || dropped.includes(key) || !(key in spec)) continue;
    if (fallback !== null && spec[key] === fallback) continue;
    params.set(key, String(spec[key]));
  }
  for (const [key, value] of Object.entries(extra)) {
    if (value !== undefined && value !== null && value !== '') params.set(key, String(value));
  }
  return params.toString();
}

// The same route answering CSV (format=csv): the download link of a plot's table.
export function csvUrl(route) {
  return route + (route.includes('?') ? '&' : '?') + 'format=csv';
}
