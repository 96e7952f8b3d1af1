photohead_add_test(head_test
  SOURCES template_head_test.cpp shape_model_test.cpp
  LIBS photohead_head photohead_head_format nlohmann_json::nlohmann_json)
# The determinism test reruns the derivation tool into a temporary directory.
target_compile_definitions(head_test PRIVATE
  PHOTOHEAD_DERIVE_TOOL="$<TARGET_FILE:photohead_derive_template>")
add_dependencies(head_test photohead_derive_template)
