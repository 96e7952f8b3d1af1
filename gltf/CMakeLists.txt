# photohead_gltf: see docs/ARCHITECTURE.md
