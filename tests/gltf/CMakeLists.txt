photohead_add_test(gltf_test
  SOURCES gltf_test.cpp
  LIBS photohead_gltf)
