photohead_add_test(landmarks_test
  SOURCES landmark68_net_test.cpp front_landmarks_test.cpp cv_image_test.cpp
  LIBS photohead_landmarks photohead_opencv nlohmann_json::nlohmann_json)
target_compile_definitions(landmarks_test PRIVATE PHOTOHEAD_NPM_DIR="${PROJECT_SOURCE_DIR}/.cache/npm")

# Measurement program for bench/landmarks.sh; not a test.
add_executable(landmarks_bench landmarks_bench.cpp)
target_link_libraries(landmarks_bench PRIVATE photohead_flags photohead_landmarks photohead_opencv nlohmann_json::nlohmann_json)
target_include_directories(landmarks_bench PRIVATE ${PROJECT_SOURCE_DIR})
# Synthetic renders need the synth library (ICT-FaceKit / template heads); optional.
if(TARGET photohead_synth AND TARGET photohead_head)
  target_link_libraries(landmarks_bench PRIVATE photohead_synth photohead_head)
  target_compile_definitions(landmarks_bench PRIVATE PHOTOHEAD_HAVE_SYNTH)
endif()

# Profile view (landmarks/profile_*), on committed synthetic renders.
photohead_add_test(profile_landmarks_test SOURCES profile_landmarks_test.cpp
  LIBS photohead_landmarks nlohmann_json::nlohmann_json)
target_compile_definitions(landmarks_bench PRIVATE PHOTOHEAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PHOTOHEAD_NPM_DIR="${PROJECT_SOURCE_DIR}/.cache/npm")
# The head-pose tests and the skin-tone profile test render the template head.
if(TARGET photohead_synth AND TARGET photohead_head)
  foreach(t landmarks_test profile_landmarks_test)
    target_link_libraries(${t} PRIVATE photohead_synth photohead_head)
    target_compile_definitions(${t} PRIVATE PHOTOHEAD_HAVE_SYNTH)
  endforeach()
endif()
