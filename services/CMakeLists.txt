# photohead_services: see docs/ARCHITECTURE.md
