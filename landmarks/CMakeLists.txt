# photohead_landmarks: see docs/ARCHITECTURE.md. Front-view (face detection, 68 landmarks, FDP
# mapping, quality) and profile-view (profile_*.cpp) sources are globbed, so adding a file
# here needs no edit; internal/ holds headers that may use cv:: types.
file(GLOB PHOTOHEAD_LANDMARKS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
photohead_add_library(photohead_landmarks
  SOURCES ${PHOTOHEAD_LANDMARKS_SOURCES}
  PUBLIC photohead_core
  PRIVATE photohead_opencv nlohmann_json::nlohmann_json)
# The hand-written convolutions are the landmark model's whole cost; -O3 lets GCC vectorise them.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/landmark68_net.cpp PROPERTIES COMPILE_OPTIONS "-O3")
