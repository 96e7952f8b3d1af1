# photohead_rig: see docs/ARCHITECTURE.md
photohead_add_library(photohead_rig
  SOURCES fap_table.cpp fapu.cpp library.cpp fap_stream.cpp face_rig.cpp rig_gltf.cpp
  PUBLIC photohead_core photohead_head photohead_gltf nlohmann_json::nlohmann_json)
