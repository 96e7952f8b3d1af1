// Reference 68-point landmarks from @vladmandic/face-api itself (pure-JS TF.js CPU backend),
// for the C++ equivalence test. Usage:
//   node face_api_landmarks.mjs NODE_MODULES_DIR MODEL_DIR CROP.rgb [CROP.rgb ...]
// Each CROP.rgb is 112*112*3 raw uint8 RGB bytes, row-major. Prints one JSON object:
//   {"backend": "...", "crops": [[x0, y0, x1, y1, ...], ...]}  136 numbers per crop,
// landmark positions in crop pixels (0..112).
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';

const [nodeModules, modelDir, ...crops] = process.argv.slice(2);
if (!nodeModules || !modelDir || crops.length === 0) {
  console.error('usage: node face_api_landmarks.mjs NODE_MODULES_DIR MODEL_DIR CROP.rgb...');
  process.exit(2);
}
const require = createRequire(path.join(nodeModules, 'noop.js'));
const tf = require('@tensorflow/tfjs');
// The node-wasm build binds to the @tensorflow/tfjs we just loaded; we select the CPU
// backend because it is pure JS and needs no .wasm download.
const faceapi = require('@vladmandic/face-api/dist/face-api.node-wasm.js');
await tf.setBackend('cpu');
await tf.ready();

const net = faceapi.nets.faceLandmark68Net;
await net.loadFromDisk(modelDir);

const out = [];
for (const file of crops) {
  const bytes = fs.readFileSync(file);
  if (bytes.length !== 112 * 112 * 3) throw new Error(`${file}: expected 37632 bytes, got ${bytes.length}`);
  const input = tf.tensor3d(new Uint8Array(bytes), [112, 112, 3], 'int32');
  const lm = await net.detectLandmarks(input);
  out.push(lm.positions.flatMap((p) => [p.x, p.y]));
  input.dispose();
}
console.log(JSON.stringify({ backend: tf.getBackend(), crops: out }));
