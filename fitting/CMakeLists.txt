# photohead_fitting: see docs/ARCHITECTURE.md. Stage internals live in fitting/internal/.
photohead_add_library(photohead_fitting
  SOURCES arap_deformer.cpp fit.cpp fit_setup.cpp global_fit.cpp global_params.cpp
          inner_parts.cpp model_fit.cpp nonrigid_fit.cpp observations.cpp occluding_contour.cpp
          rigid_groups.cpp silhouette.cpp soft_deformer.cpp
  PUBLIC photohead_core photohead_head
  PRIVATE photohead_render photohead_opencv)
