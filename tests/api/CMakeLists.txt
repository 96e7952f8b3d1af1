# Tests of the photohead binary itself.
photohead_add_test(cli_test
  SOURCES cli_test.cpp
  LIBS photohead_core nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE PHOTOHEAD_CLI_PATH="$<TARGET_FILE:photohead>")
add_dependencies(cli_test photohead)

# The service's HTTP API against a real server on a loopback port (uses httplib's client).
find_package(PkgConfig REQUIRED)
pkg_check_modules(PHOTOHEAD_HTTPLIB_CLIENT REQUIRED IMPORTED_TARGET cpp-httplib)
photohead_add_test(server_api_test
  SOURCES server_test.cpp
  LIBS photohead_server photohead_synth photohead_head PkgConfig::PHOTOHEAD_HTTPLIB_CLIENT
       nlohmann_json::nlohmann_json)

# docs/openapi.json, linted by npm @redocly/cli (deploy/npm; errors fail, warnings are shown).
set(PHOTOHEAD_NPM_MODULES "${PROJECT_SOURCE_DIR}/.cache/npm/node_modules")
add_test(NAME openapi_lint
  COMMAND ${PHOTOHEAD_NPM_MODULES}/.bin/redocly lint --format=stylish
          ${PROJECT_SOURCE_DIR}/docs/openapi.json)
set_tests_properties(openapi_lint PROPERTIES ENVIRONMENT "REDOCLY_TELEMETRY=off;REDOCLY_SUPPRESS_UPDATE_NOTICE=true"
  TIMEOUT 120)

# The web UI in Debian's chromium (headless, WebGL through SwiftShader) driven by npm
# playwright-core: upload, the 3D viewer drew the head, drag a landmark, refit, approve.
if(TARGET photohead)
  add_test(NAME web_ui_browser_test
    COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/../web/browser_test.mjs $<TARGET_FILE:photohead>
            ${PHOTOHEAD_NPM_MODULES})
  set_tests_properties(web_ui_browser_test PROPERTIES TIMEOUT 600
    ENVIRONMENT "PHOTOHEAD_ASSET_DIR=${PHOTOHEAD_ASSET_DIR}")
endif()
