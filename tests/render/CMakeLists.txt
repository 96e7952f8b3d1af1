photohead_add_test(render_test
  SOURCES rasterize_test.cpp renderer_test.cpp
  LIBS photohead_render)
