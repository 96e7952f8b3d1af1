photohead_add_test(texturing_test
  SOURCES color_test.cpp poisson_test.cpp uv_raster_test.cpp atlas_test.cpp texture_builder_test.cpp
  LIBS photohead_texturing photohead_render photohead_head)

# Ground-truth benchmark program for bench/run texturing (source under bench/texturing/).
add_executable(texturing_bench ${PROJECT_SOURCE_DIR}/bench/texturing/texturing_bench.cpp)
target_link_libraries(texturing_bench PRIVATE photohead_flags photohead_texturing photohead_render
  photohead_head)
