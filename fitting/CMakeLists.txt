# photohead_fitting: see docs/ARCHITECTURE.md
photohead_add_library(photohead_fitting
  SOURCES arap_deformer.cpp fit.cpp inner_parts.cpp model_fit.cpp silhouette.cpp soft_deformer.cpp
  PUBLIC photohead_core photohead_head
  PRIVATE photohead_opencv)
