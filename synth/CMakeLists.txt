# photohead_synth: see docs/ARCHITECTURE.md
# Needs the template head and the renderer; skipped until both libraries exist.
if(TARGET photohead_head AND TARGET photohead_render)
  photohead_add_library(photohead_synth
    SOURCES heads.cpp photo.cpp realistic.cpp dress.cpp realistic_photo.cpp
    PUBLIC photohead_core
    PRIVATE photohead_head photohead_render nlohmann_json::nlohmann_json)
endif()
