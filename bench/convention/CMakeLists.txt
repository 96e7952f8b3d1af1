# bench/convention.sh: the front landmark net against dlib's shape predictor on real faces.
add_executable(convention_bench convention_bench.cpp)
target_link_libraries(convention_bench PRIVATE photohead_flags photohead_landmarks photohead_opencv
  photohead_head dlib::dlib nlohmann_json::nlohmann_json)
target_include_directories(convention_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(convention_bench PRIVATE PHOTOHEAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
