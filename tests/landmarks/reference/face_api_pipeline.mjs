// face-api's own full pipeline (SSD MobileNet v1 detector + FaceLandmark68Net) on raw RGB
// images, pure-JS TF.js CPU backend. Used to calibrate photohead's crop placement and as a
// second reference. Usage:
//   node face_api_pipeline.mjs NODE_MODULES_DIR MODEL_DIR W H IMAGE.rgb [W H IMAGE.rgb ...]
// Prints {"images": [{"faces": [{"box": [x, y, w, h], "score": s, "points": [x0, y0, ...]}]}]}.
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';

const [nodeModules, modelDir, ...rest] = process.argv.slice(2);
const require = createRequire(path.join(nodeModules, 'noop.js'));
const tf = require('@tensorflow/tfjs');
const faceapi = require('@vladmandic/face-api/dist/face-api.node-wasm.js');
await tf.setBackend('cpu');
await tf.ready();
await faceapi.nets.ssdMobilenetv1.loadFromDisk(modelDir);
await faceapi.nets.faceLandmark68Net.loadFromDisk(modelDir);

const images = [];
for (let i = 0; i + 2 < rest.length; i += 3) {
  const [w, h, file] = [Number(rest[i]), Number(rest[i + 1]), rest[i + 2]];
  const input = tf.tensor3d(new Uint8Array(fs.readFileSync(file)), [h, w, 3], 'int32');
  const dets = await faceapi.detectAllFaces(input, new faceapi.SsdMobilenetv1Options({ minConfidence: 0.5 }))
    .withFaceLandmarks();
  images.push({
    faces: dets.map((d) => ({
      box: [d.detection.box.x, d.detection.box.y, d.detection.box.width, d.detection.box.height],
      score: d.detection.score,
      points: d.landmarks.positions.flatMap((p) => [p.x, p.y]),
    })),
  });
  input.dispose();
}
console.log(JSON.stringify({ images }));
