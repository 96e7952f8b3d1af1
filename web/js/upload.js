// Upload page: two photos with previews, progress by stage, then the head in the 3D viewer.
import { api, waitForHead, scoreClass } from '/js/api.js';
import { HeadViewer } from '/js/viewer.js';

const $ = (id) => document.getElementById(id);
const viewer = new HeadViewer($('viewer'));
const files = {};

for (const view of ['front', 'profile']) {
  $(view).addEventListener('change', (e) => {
    files[view] = e.target.files[0];
    const img = $(`${view}-preview`);
    if (files[view]) { img.src = URL.createObjectURL(files[view]); img.hidden = false; }
    $('submit').disabled = !(files.front && files.profile);
    $('status').textContent = files.front && files.profile ? 'Ready.' : 'Pick two photos.';
  });
}

function showStage(h) {
  const order = ['uploaded', 'queued', 'processing', 'awaiting_review'];
  const at = h.state === 'failed' ? order.indexOf('processing') : Math.max(order.indexOf(h.state), 0);
  for (const li of $('stages').children) {
    const i = order.indexOf(li.dataset.s);
    li.className = i < at || h.state === 'awaiting_review' ? 'done' : i === at ? (h.state === 'failed' ? 'fail' : 'now') : '';
  }
  $('status').textContent = h.state === 'processing' ? `processing: ${h.stage}`
    : h.state === 'failed' ? `failed: ${h.error.code}` : h.state;
  $('status').dataset.state = h.state;
}

$('submit').addEventListener('click', async () => {
  $('submit').disabled = true;
  $('error').textContent = '';
  const form = new FormData();
  form.append('front', files.front);
  form.append('profile', files.profile);
  try {
    const created = await api('/v1/heads', { method: 'POST', body: form,
      headers: { 'Idempotency-Key': crypto.randomUUID() } });
    showStage(created);
    const h = await waitForHead(created.id, showStage);
    if (h.state === 'failed') throw new Error(`${h.error.code}: ${h.error.message}`);
    const morphs = await viewer.load(h.links.glb);
    const q = h.quality;
    $('result').innerHTML = `Quality <span class="score ${scoreClass(q)}">${q.toFixed(2)}</span>,
      ${morphs.length} morph targets. <a id="review-link" href="${h.links.review_page}">Review this head</a>`;
  } catch (e) {
    $('error').textContent = e.message;
  } finally {
    $('submit').disabled = false;
  }
});
