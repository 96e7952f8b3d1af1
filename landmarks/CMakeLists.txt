# photohead_landmarks: see docs/ARCHITECTURE.md
