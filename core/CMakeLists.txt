photohead_add_library(photohead_core
  SOURCES error.cpp mesh.cpp image.cpp camera.cpp landmarks.cpp assets.cpp
  PUBLIC Eigen3::Eigen OpenMesh::Core
  PRIVATE turbojpeg PNG::PNG ${CMAKE_DL_LIBS})
target_compile_definitions(photohead_core PRIVATE PHOTOHEAD_DEFAULT_ASSET_DIR="${PHOTOHEAD_ASSET_DIR}")

# OpenImageIO as a dlopen'ed module (see core/internal/oiio_codec.h for why). It is placed
# next to the CLI and its absolute build path is compiled in, so tests find it too.
add_library(photohead_oiio MODULE oiio_codec.cpp)
target_include_directories(photohead_oiio PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(photohead_oiio PRIVATE photohead_flags OpenImageIO::OpenImageIO Eigen3::Eigen)
set_target_properties(photohead_oiio PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/api)
target_compile_definitions(photohead_core PRIVATE
  PHOTOHEAD_OIIO_MODULE_PATH="$<TARGET_FILE:photohead_oiio>")
add_dependencies(photohead_core photohead_oiio)
