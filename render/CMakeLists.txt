# photohead_render: see docs/ARCHITECTURE.md
