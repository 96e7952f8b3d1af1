// Review page: the queue (QA score, reasons), and for one head the 3D viewer with its morph
// targets, thumbnails, the photos with the detected landmarks (draggable), refit with a
// before/after comparison, and the decision.
import { api, waitForHead, scoreClass } from '/js/api.js';
import { HeadViewer } from '/js/viewer.js';

const $ = (id) => document.getElementById(id);
const SVG = 'http://www.w3.org/2000/svg';
const viewer = new HeadViewer($('viewer'));
let head = null;
let moved = { front: {}, profile: {} };

async function loadQueue() {
  const q = await api(`/v1/review-queue?state=${encodeURIComponent($('filter').value)}`);
  const rows = q.heads.map((h) => {
    const score = h.quality === null ? '–' : h.quality.toFixed(2);
    const reasons = (h.reasons || []).map((r) => `<li>${r}</li>`).join('');
    const img = h.links.thumbnail ? `<img src="${h.links.thumbnail}" alt="">` : '';
    return `<tr class="pick${head && head.id === h.id ? ' sel' : ''}" data-id="${h.id}"><td>${img}</td>
      <td><b>${h.id}</b> <span class="pill">${h.state}</span><ul class="reasons">${reasons}</ul></td>
      <td class="score ${scoreClass(h.quality)}">${score}</td></tr>`;
  });
  $('queue').innerHTML = rows.join('') || '<tr><td class="muted">nothing here</td></tr>';
  for (const tr of $('queue').querySelectorAll('tr.pick'))
    tr.addEventListener('click', () => openHead(tr.dataset.id));
}

function showHeadFacts(h) {
  $('head-id').textContent = h.id;
  $('head-state').textContent = h.state + (h.stage ? `: ${h.stage}` : '');
  $('head-state').dataset.state = h.state;
  $('head-version').textContent = h.version;
  $('head-quality').textContent = h.quality === null ? '–' : h.quality.toFixed(2);
  $('head-quality').className = `score ${scoreClass(h.quality)}`;
  $('head-reasons').innerHTML = (h.reasons || []).map((r) => `<li>${r}</li>`).join('')
    + (h.error ? `<li class="error">${h.error.code}: ${h.error.message}</li>` : '');
}

// Circles for each landmark in original-photo pixels (report positions / decode_scale).
function drawLandmarks(view, report) {
  const photo = report.photos[view];
  const scale = photo.decode_scale || 1;
  const svg = $(`${view}-overlay`);
  svg.setAttribute('viewBox', `0 0 ${photo.width} ${photo.height}`);
  svg.innerHTML = '';
  const points = view === 'front' ? [...report.front.ibug, ...(report.front.fdp || [])]
    : (report.profile.landmarks || []);
  const r = Math.max(photo.width, photo.height) / 160;
  for (const p of points) {
    if (view === 'front' && p.id.startsWith('fdp.') && p.id !== 'fdp.3.5' && p.id !== 'fdp.3.6') continue;
    const c = document.createElementNS(SVG, 'circle');
    c.setAttribute('cx', p.x / scale);
    c.setAttribute('cy', p.y / scale);
    c.setAttribute('r', r);
    c.dataset.id = p.id;
    const title = document.createElementNS(SVG, 'title');
    title.textContent = `${p.id} (confidence ${(p.confidence ?? 1).toFixed(2)})`;
    c.appendChild(title);
    svg.appendChild(c);
  }
  enableDrag(view, svg);
}

function enableDrag(view, svg) {
  let dragging = null;
  const toSvg = (e) => {
    const pt = svg.createSVGPoint();
    pt.x = e.clientX; pt.y = e.clientY;
    return pt.matrixTransform(svg.getScreenCTM().inverse());
  };
  svg.onpointerdown = (e) => {
    if (e.target.tagName !== 'circle') return;
    dragging = e.target;
    svg.setPointerCapture(e.pointerId);
    e.preventDefault();
  };
  svg.onpointermove = (e) => {
    if (!dragging) return;
    const p = toSvg(e);
    dragging.setAttribute('cx', p.x);
    dragging.setAttribute('cy', p.y);
  };
  svg.onpointerup = () => {
    if (!dragging) return;
    dragging.classList.add('moved');
    moved[view][dragging.dataset.id] = { x: +dragging.getAttribute('cx'), y: +dragging.getAttribute('cy') };
    dragging = null;
    const n = Object.keys(moved.front).length + Object.keys(moved.profile).length;
    $('moved-count').textContent = n;
    $('refit').disabled = n === 0;
  };
}

function showCompare(h) {
  const done = h.versions.filter((v) => v.state === 'done');
  if (done.length < 2) return;
  const [before, after] = done.slice(-2);
  const fig = (v, label) => `<figure><img src="/v1/heads/${h.id}/thumbnails/front.png?version=${v.version}" alt="">
    <figcaption>${label} v${v.version}: quality <b>${v.quality.toFixed(2)}</b>
    <button data-v="${v.version}">view in 3D</button></figcaption></figure>`;
  $('compare').innerHTML = fig(before, 'before') + fig(after, 'after');
  for (const b of $('compare').querySelectorAll('button'))
    b.addEventListener('click', () => loadGlb(`/v1/heads/${h.id}/head.glb?version=${b.dataset.v}`));
}

async function loadGlb(url) {
  const morphs = await viewer.load(url);
  $('morph').innerHTML = '<option value="">(neutral)</option>'
    + morphs.map((m) => `<option>${m}</option>`).join('');
}

async function openHead(id) {
  head = await api(`/v1/heads/${id}`);
  history.replaceState(null, '', `/review.html?id=${id}`);
  moved = { front: {}, profile: {} };
  $('moved-count').textContent = 0;
  $('refit').disabled = true;
  $('detail').hidden = false;
  showHeadFacts(head);
  for (const tr of $('queue').querySelectorAll('tr.pick')) tr.classList.toggle('sel', tr.dataset.id === id);
  for (const view of ['front', 'profile']) $(`${view}-photo`).querySelector('img').src = head.links.photos[view];
  if (!head.version) return;
  const v = `?version=${head.version}`;
  for (const t of ['front', '45', 'side']) $(`th-${t}`).src = `/v1/heads/${id}/thumbnails/${t}.png${v}`;
  const report = await api(`/v1/heads/${id}/report.json${v}`);
  drawLandmarks('front', report);
  drawLandmarks('profile', report);
  showCompare(head);
  await loadGlb(`/v1/heads/${id}/head.glb${v}`);
}

$('morph').addEventListener('change', () => viewer.showMorph($('morph').value, +$('morph-weight').value));
$('morph-weight').addEventListener('input', () => viewer.showMorph($('morph').value, +$('morph-weight').value));
$('filter').addEventListener('change', loadQueue);

$('refit').addEventListener('click', async () => {
  const body = { schema: 'photohead.landmarks/1' };
  for (const view of ['front', 'profile']) {
    const pts = Object.entries(moved[view]).map(([id, p]) => ({ id, x: p.x, y: p.y }));
    if (pts.length) body[view] = pts;
  }
  $('refit').disabled = true;
  $('refit-status').textContent = 'refitting…';
  try {
    await api(`/v1/heads/${head.id}/landmarks`, { method: 'POST', body: JSON.stringify(body),
      headers: { 'Content-Type': 'application/json' } });
    const h = await waitForHead(head.id, showHeadFacts);
    $('refit-status').textContent = h.error ? `refit failed: ${h.error.code}` : `version ${h.version} built`;
    $('refit-status').dataset.version = h.version;
    await openHead(head.id);
    await loadQueue();
  } catch (e) {
    $('refit-status').textContent = e.message;
  }
});

for (const decision of ['approve', 'reject', 'flag']) {
  $(decision).addEventListener('click', async () => {
    try {
      const h = await api(`/v1/heads/${head.id}/review`, { method: 'POST',
        headers: { 'Content-Type': 'application/json' },
        body: JSON.stringify({ decision, note: $('note').value }) });
      showHeadFacts(h);
      $('decision-status').textContent = `${h.state}`;
      $('decision-status').dataset.state = h.state;
      await loadQueue();
    } catch (e) {
      $('decision-status').textContent = e.message;
    }
  });
}

await loadQueue();
const wanted = new URLSearchParams(location.search).get('id');
if (wanted) await openHead(wanted);
