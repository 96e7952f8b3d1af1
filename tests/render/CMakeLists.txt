photohead_add_test(render_test
  SOURCES rasterize_test.cpp renderer_test.cpp
  LIBS photohead_render)

# Timing program for bench/render.sh (not a test).
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE photohead_flags photohead_render)
target_include_directories(render_bench PRIVATE ${PROJECT_SOURCE_DIR})
