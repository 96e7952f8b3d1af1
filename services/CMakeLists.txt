# photohead_services: the pipeline (build one head) and the batch runner.
photohead_add_library(photohead_services
  SOURCES batch.cpp
  PUBLIC photohead_core
  PRIVATE nlohmann_json::nlohmann_json)
