# fitting_bench: bench/fitting.sh runs it (ICT-FaceKit oracle benchmark of photohead_fitting).
add_executable(fitting_bench fitting_bench.cpp)
target_link_libraries(fitting_bench PRIVATE photohead_flags photohead_fitting photohead_render photohead_synth photohead_landmarks photohead_core photohead_opencv
  nlohmann_json::nlohmann_json)
if(TARGET photohead_head)
  target_link_libraries(fitting_bench PRIVATE photohead_head)
  target_compile_definitions(fitting_bench PRIVATE PHOTOHEAD_HAVE_HEAD=1)
endif()
target_include_directories(fitting_bench PRIVATE ${PROJECT_SOURCE_DIR})
