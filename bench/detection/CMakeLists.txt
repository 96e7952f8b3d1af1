# bench/detection.sh: front-face detection on real photos that Debian and npm packages ship.
add_executable(detection_bench detection_bench.cpp)
target_link_libraries(detection_bench PRIVATE photohead_flags photohead_landmarks photohead_opencv
  nlohmann_json::nlohmann_json)
target_include_directories(detection_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(detection_bench PRIVATE PHOTOHEAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
