photohead_add_test(landmarks_test
  SOURCES landmark68_net_test.cpp front_landmarks_test.cpp front_detection_test.cpp cv_image_test.cpp
          front_eyes_test.cpp background_spread_test.cpp
  LIBS photohead_landmarks photohead_opencv nlohmann_json::nlohmann_json)
target_compile_definitions(landmarks_test PRIVATE PHOTOHEAD_NPM_DIR="${PROJECT_SOURCE_DIR}/.cache/npm")

# Profile view (landmarks/profile_*), on committed synthetic renders.
photohead_add_test(profile_landmarks_test SOURCES profile_landmarks_test.cpp
  LIBS photohead_landmarks nlohmann_json::nlohmann_json)
# The profile detector's stages one by one (landmarks/internal/profile_stages.h).
photohead_add_test(profile_stages_test SOURCES profile_stages_test.cpp
  LIBS photohead_landmarks photohead_opencv nlohmann_json::nlohmann_json)
# Realistic renders of ICT people (clutter, hair, pinhole, 60-100 degrees); needs synth.
if(TARGET photohead_synth)
  photohead_add_test(profile_realistic_test SOURCES profile_realistic_test.cpp
    LIBS photohead_landmarks photohead_synth)
  photohead_add_test(front_skin_test SOURCES front_skin_test.cpp
    LIBS photohead_landmarks photohead_synth)
endif()
# The head-pose tests and the skin-tone profile test render the template head.
if(TARGET photohead_synth AND TARGET photohead_head)
  foreach(t landmarks_test profile_landmarks_test profile_stages_test)
    target_link_libraries(${t} PRIVATE photohead_synth photohead_head)
    target_compile_definitions(${t} PRIVATE PHOTOHEAD_HAVE_SYNTH)
  endforeach()
endif()
