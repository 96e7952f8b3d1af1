# photohead_texturing: see docs/ARCHITECTURE.md. Internal headers (stage types, cv:: allowed)
# live in texturing/internal/.
photohead_add_library(photohead_texturing
  SOURCES color.cpp poisson.cpp uv_raster.cpp atlas.cpp atlas_pack.cpp texture_builder.cpp
    texture_tables.cpp texture_views.cpp texture_shading.cpp texture_compose.cpp texture_seam.cpp
  PUBLIC photohead_core photohead_head photohead_render
  PRIVATE photohead_opencv)
