# photohead_rig: see docs/ARCHITECTURE.md
