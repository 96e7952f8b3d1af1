// Usage: node three_load.mjs NODE_MODULES_DIR FILE.glb
// Loads a GLB with three.js's GLTFLoader under Node and prints one JSON line:
// {"meshes": [{"name", "morphTargets": [names...]}], "animations": [{"name", "tracks", "duration"}],
//  "nodes": [names...]}
// Node has no DOM, so images are stubbed: a fake <img> that "loads" immediately. Exit 2 when the
// loader could not run.
import fs from 'fs';
import path from 'path';
import {pathToFileURL} from 'url';

const [modulesDir, file] = process.argv.slice(2);
const three = pathToFileURL(path.join(modulesDir, 'three', 'build', 'three.module.js')).href;
const loaderUrl =
    pathToFileURL(path.join(modulesDir, 'three', 'examples', 'jsm', 'loaders', 'GLTFLoader.js')).href;

class FakeImage {
  constructor() { this.listeners = {}; this.width = 1; this.height = 1; }
  addEventListener(type, fn) { this.listeners[type] = fn; }
  removeEventListener(type) { delete this.listeners[type]; }
  set src(v) { this._src = v; setTimeout(() => this.listeners.load && this.listeners.load({}), 0); }
  get src() { return this._src; }
}
globalThis.self = globalThis;
globalThis.document = {createElementNS: () => new FakeImage()};

try {
  await import(three);
  const {GLTFLoader} = await import(loaderUrl);
  const bytes = fs.readFileSync(file);
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const loader = new GLTFLoader();
  loader.parse(buffer, '', (gltf) => {
    const meshes = [];
    const nodes = [];
    gltf.scene.traverse((o) => {
      nodes.push(o.name);
      if (o.isMesh && o.morphTargetDictionary)
        meshes.push({name: o.name, parent: o.parent ? o.parent.name : '',
                     morphTargets: Object.keys(o.morphTargetDictionary)});
    });
    const animations = gltf.animations.map(
        (a) => ({name: a.name, tracks: a.tracks.map((t) => t.name), duration: a.duration}));
    console.log(JSON.stringify({meshes, animations, nodes}));
  }, (err) => {
    console.error('GLTFLoader failed: ' + err);
    process.exit(2);
  });
} catch (e) {
  console.error('three.js could not run: ' + e.stack);
  process.exit(2);
}
