# bench/render.sh: renderMesh timings.
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE photohead_flags photohead_render)
target_include_directories(render_bench PRIVATE ${PROJECT_SOURCE_DIR})
