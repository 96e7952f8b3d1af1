photohead_add_test(render_test
  SOURCES renderer_test.cpp
  LIBS photohead_render)
