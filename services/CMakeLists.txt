# photohead_services: the pipeline (build one head) and the batch runner.
photohead_add_library(photohead_services
  SOURCES batch.cpp landmark_corrections.cpp options_json.cpp pipeline.cpp pipeline_report.cpp
  PUBLIC photohead_core photohead_landmarks photohead_fitting photohead_texturing photohead_rig
  PRIVATE photohead_opencv photohead_head photohead_render photohead_gltf nlohmann_json::nlohmann_json)
