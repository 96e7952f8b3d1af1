# photohead_api: see docs/ARCHITECTURE.md
