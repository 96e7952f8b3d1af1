# photohead_texturing: see docs/ARCHITECTURE.md
