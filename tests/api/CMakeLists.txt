# Tests of the photohead binary itself.
photohead_add_test(cli_test
  SOURCES cli_test.cpp
  LIBS photohead_core nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE PHOTOHEAD_CLI_PATH="$<TARGET_FILE:photohead>")
add_dependencies(cli_test photohead)
