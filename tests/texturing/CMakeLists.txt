photohead_add_test(texturing_test
  SOURCES color_test.cpp poisson_test.cpp uv_raster_test.cpp atlas_test.cpp texture_builder_test.cpp
    texture_stages_test.cpp
  LIBS photohead_texturing photohead_render photohead_head)

