// Small helpers over the service's API (docs/openapi.json).
export async function api(path, options = {}) {
  const res = await fetch(path, options);
  const type = res.headers.get('Content-Type') || '';
  const body = type.includes('json') ? await res.json() : await res.text();
  if (!res.ok) {
    const err = new Error(body && body.detail ? `${body.code}: ${body.detail}` : `HTTP ${res.status}`);
    err.problem = body;
    throw err;
  }
  return body;
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Polls a head until no build is pending; calls onUpdate with each status.
export async function waitForHead(id, onUpdate) {
  for (;;) {
    const h = await api(`/v1/heads/${id}`);
    onUpdate(h);
    if (h.state !== 'queued' && h.state !== 'processing' && !h.pending_version) return h;
    await sleep(400);
  }
}

export function scoreClass(q) {
  if (q === null || q === undefined) return '';
  return q < 0.4 ? 'low' : q < 0.7 ? 'mid' : 'high';
}
