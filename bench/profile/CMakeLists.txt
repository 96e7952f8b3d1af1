# bench/profile.sh: the profile-photo benchmark (landmarks/profile_*, synth/).
add_executable(profile_bench profile_bench.cpp)
target_link_libraries(profile_bench PRIVATE photohead_flags photohead_synth photohead_landmarks
  photohead_head photohead_opencv)
