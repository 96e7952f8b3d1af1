# photohead_render: see docs/ARCHITECTURE.md
photohead_add_library(photohead_render
  SOURCES rasterize.cpp renderer.cpp
  PUBLIC photohead_core)
