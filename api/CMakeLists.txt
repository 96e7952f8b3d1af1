# The photohead CLI. Each subcommand is one cmd_<name>.cpp that registers itself, compiled
# straight into the executable (not a static library) so its registrar is never dropped.
file(GLOB PHOTOHEAD_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
photohead_add_library(photohead_cli_args SOURCES args.cpp PUBLIC photohead_core)
add_executable(photohead main.cpp ${PHOTOHEAD_COMMAND_SOURCES})
target_link_libraries(photohead PRIVATE photohead_flags photohead_cli_args)
foreach(lib photohead_head photohead_render photohead_gltf photohead_synth photohead_landmarks
            photohead_fitting photohead_texturing photohead_rig photohead_services photohead_server)
  if(TARGET ${lib})
    target_link_libraries(photohead PRIVATE ${lib})
  endif()
endforeach()
# `serve` finds the web UI, docs/openapi.json and the npm packages in the source tree.
set_source_files_properties(cmd_serve.cpp PROPERTIES
  COMPILE_DEFINITIONS PHOTOHEAD_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
