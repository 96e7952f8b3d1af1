photohead_add_test(gltf_test
  SOURCES gltf_test.cpp
  LIBS photohead_gltf)

# End-to-end check of `photohead export-template` (needs the head library and the CLI).
if(TARGET photohead_head AND TARGET photohead)
  photohead_add_test(gltf_template_test
    SOURCES template_glb_test.cpp
    LIBS photohead_gltf photohead_head)
  target_compile_definitions(gltf_template_test PRIVATE PHOTOHEAD_CLI="$<TARGET_FILE:photohead>")
  add_dependencies(gltf_template_test photohead)
endif()
