# photohead_texturing: see docs/ARCHITECTURE.md
photohead_add_library(photohead_texturing
  SOURCES color.cpp poisson.cpp uv_raster.cpp atlas.cpp texture_builder.cpp
  PUBLIC photohead_core photohead_head photohead_render
  PRIVATE photohead_opencv)
