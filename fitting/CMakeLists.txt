# photohead_fitting: see docs/ARCHITECTURE.md
photohead_add_library(photohead_fitting
  SOURCES arap_deformer.cpp fit.cpp inner_parts.cpp silhouette.cpp soft_deformer.cpp
  PUBLIC photohead_core
  PRIVATE photohead_render photohead_opencv)
