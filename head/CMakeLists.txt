# photohead_head: see docs/ARCHITECTURE.md
