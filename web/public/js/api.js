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

// The spec keys the form shows (all but seed), in the server's order, with its defaults
// (null: required), kinds and words: GET /api/v1/spec/fields, filled by loadSpecFields.
export const SPEC_KEYS = [];
// The keys of a parameter point: a spec without seed and t_end.
export const POINT_KEYS = [];

// Reads the spec fields from the server once, before the form and the plots are built.
export async function loadSpecFields() {
  const answer = await getJson('/api/v1/spec/fields');
  SPEC_KEYS.length = 0;
  POINT_KEYS.length = 0;
  for (const field of answer.fields) {
    if (field.key === 'seed') continue;
    SPEC_KEYS.push(field);
    if (field.trajectory) POINT_KEYS.push(field.key);
  }
}

// The query string that selects `spec`'s parameter point, leaving out `dropped` keys
// (the varied key of a family route) and keys at their defaults, plus `extra`.
export function pointQuery(spec, dropped = [], extra = {}) {
  const params = new URLSearchParams();
  for (const { key, default: fallback } of SPEC_KEYS) {
    // A list (protocol glass's temperatures) selects no point: a query names numbers and words.
    if (key === 't_end' || dropped.includes(key) || !(key in spec) || Array.isArray(spec[key])) continue;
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
