# photohead_fitting: see docs/ARCHITECTURE.md
