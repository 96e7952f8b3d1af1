# photohead_synth: see docs/ARCHITECTURE.md
