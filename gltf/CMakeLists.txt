# photohead_gltf: see docs/ARCHITECTURE.md
# Debian ships tinygltf as a shared library with a CMake config (README.Debian); only the
# reader uses it.
find_package(TinyGLTF REQUIRED)
photohead_add_library(photohead_gltf
  SOURCES glb_writer.cpp glb_reader.cpp gltf_mesh.cpp
  PUBLIC photohead_core nlohmann_json::nlohmann_json
  PRIVATE TinyGLTF::TinyGLTF)
