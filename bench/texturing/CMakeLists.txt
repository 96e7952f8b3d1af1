# bench/texturing.sh: the texture stage against ground-truth renders.
add_executable(texturing_bench texturing_bench.cpp)
target_link_libraries(texturing_bench PRIVATE photohead_flags photohead_texturing photohead_render
  photohead_head)
