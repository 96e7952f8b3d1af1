# photohead_rig: see docs/ARCHITECTURE.md
photohead_add_library(photohead_rig
  SOURCES fap_table.cpp fapu.cpp library.cpp fap_stream.cpp face_rig.cpp rig_gltf.cpp talking_head.cpp
  PUBLIC photohead_core photohead_head photohead_gltf nlohmann_json::nlohmann_json)

# Review renders of the visemes and expressions (docs/visemes/), run by hand or bench/rig.sh.
if(TARGET photohead_render)
  add_executable(photohead_render_visemes tools/render_visemes.cpp)
  target_link_libraries(photohead_render_visemes PRIVATE photohead_flags photohead_rig photohead_render)
endif()
