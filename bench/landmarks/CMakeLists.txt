# bench/landmarks.sh: the front landmark stage on reference images and synthetic renders.
add_executable(landmarks_bench landmarks_bench.cpp)
target_link_libraries(landmarks_bench PRIVATE photohead_flags photohead_landmarks photohead_opencv
  photohead_synth photohead_head nlohmann_json::nlohmann_json)
target_include_directories(landmarks_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(landmarks_bench PRIVATE PHOTOHEAD_HAVE_SYNTH
  PHOTOHEAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PHOTOHEAD_NPM_DIR="${PROJECT_SOURCE_DIR}/.cache/npm")
