photohead_add_library(photohead_core
  SOURCES error.cpp mesh.cpp image.cpp camera.cpp landmarks.cpp assets.cpp
  PUBLIC Eigen3::Eigen OpenMesh::Core
  PRIVATE OpenImageIO::OpenImageIO turbojpeg)
target_compile_definitions(photohead_core PRIVATE PHOTOHEAD_DEFAULT_ASSET_DIR="${PHOTOHEAD_ASSET_DIR}")
