photohead_add_test(landmarks_test
  SOURCES landmark68_net_test.cpp
  LIBS photohead_landmarks nlohmann_json::nlohmann_json)
target_compile_definitions(landmarks_test PRIVATE PHOTOHEAD_NPM_DIR="${PROJECT_SOURCE_DIR}/.cache/npm")
