// A three.js viewer for a head's GLB (served from npm's three under /vendor/three): orbit
// controls, the morph targets (visemes, expressions) exposed for a preview slider.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export class HeadViewer {
  constructor(canvas) {
    this.canvas = canvas;
    // preserveDrawingBuffer lets a test read the drawn pixels back.
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xdfe3ea);
    this.camera = new THREE.PerspectiveCamera(30, 1, 0.01, 100);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 1.6));
    const key = new THREE.DirectionalLight(0xffffff, 1.6);
    key.position.set(1, 1.5, 2);
    this.scene.add(key);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.enableDamping = true;
    this.meshes = [];
    this.model = null;
    const loop = () => {
      this.resize();
      this.controls.update();
      this.renderer.render(this.scene, this.camera);
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  resize() {
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    if (this.canvas.width !== Math.floor(w * this.renderer.getPixelRatio()) ||
        this.canvas.height !== Math.floor(h * this.renderer.getPixelRatio())) {
      this.renderer.setSize(w, h, false);
      this.camera.aspect = w / Math.max(h, 1);
      this.camera.updateProjectionMatrix();
    }
  }

  // Loads a GLB; resolves to the morph target names.
  async load(url) {
    this.canvas.dataset.loaded = '0';
    const gltf = await new GLTFLoader().loadAsync(url);
    if (this.model) this.scene.remove(this.model);
    this.model = gltf.scene;
    this.scene.add(this.model);
    this.meshes = [];
    this.model.traverse((o) => { if (o.isMesh && o.morphTargetDictionary) this.meshes.push(o); });
    const box = new THREE.Box3().setFromObject(this.model);
    const centre = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3()).length();
    this.controls.target.copy(centre);
    this.camera.position.copy(centre).add(new THREE.Vector3(0, 0, size * 1.6));
    this.camera.near = size / 100;
    this.camera.far = size * 100;
    this.camera.updateProjectionMatrix();
    const names = new Set();
    for (const m of this.meshes) Object.keys(m.morphTargetDictionary).forEach((n) => names.add(n));
    // Two frames later the head is on the canvas.
    requestAnimationFrame(() => requestAnimationFrame(() => { this.canvas.dataset.loaded = '1'; }));
    return [...names].sort();
  }

  // Sets one morph target's weight (0..1), the others to 0.
  showMorph(name, weight) {
    for (const m of this.meshes) {
      m.morphTargetInfluences.fill(0);
      const i = m.morphTargetDictionary[name];
      if (i !== undefined) m.morphTargetInfluences[i] = weight;
    }
  }
}
