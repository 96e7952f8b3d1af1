# Benchmark programs; bench/run NAME is the entry point.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fitting/CMakeLists.txt)
  add_subdirectory(fitting)
endif()
# bench/profile.sh: the profile-photo benchmark (landmarks/profile_*, synth/).
if(TARGET photohead_synth AND TARGET photohead_landmarks AND EXISTS ${PROJECT_SOURCE_DIR}/landmarks/profile_landmarks.h)
  add_executable(profile_bench profile_bench.cpp)
  target_link_libraries(profile_bench PRIVATE photohead_flags photohead_synth photohead_landmarks photohead_head photohead_opencv)
endif()
# bench/e2e.sh: end-to-end accuracy on ICT-FaceKit renders (services/, synth/).
if(TARGET photohead_services AND TARGET photohead_synth)
  add_subdirectory(e2e)
endif()
