# photohead_head: see docs/ARCHITECTURE.md
find_package(assimp REQUIRED CONFIG)

# The template's on-disk format, shared by the library and the head tools.
photohead_add_library(photohead_head_format
  SOURCES template_format.cpp
  PUBLIC photohead_core)

photohead_add_library(photohead_head
  SOURCES template_head.cpp shape_model.cpp
  PUBLIC photohead_core
  PRIVATE photohead_head_format nlohmann_json::nlohmann_json)

# Derivation tool: the only place assimp is used.
add_executable(photohead_derive_template derive_template.cpp)
target_link_libraries(photohead_derive_template PRIVATE photohead_flags photohead_head_format
  photohead_core assimp::assimp nlohmann_json::nlohmann_json)

# Annotation tool (run by hand; its output is committed under head/annotations/).
add_executable(photohead_annotate_template annotate_template.cpp)
target_link_libraries(photohead_annotate_template PRIVATE photohead_flags photohead_head_format
  photohead_core nlohmann_json::nlohmann_json)

# Review plots of the template with its annotations (docs/template_*.png).
add_executable(photohead_plot_template plot_template.cpp)
target_link_libraries(photohead_plot_template PRIVATE photohead_flags photohead_head
  photohead_opencv)

# Derive the template into the asset cache at build time.
set(PHOTOHEAD_TEMPLATE_SOURCE "${PHOTOHEAD_ASSET_DIR}/source/human.zae")
set(PHOTOHEAD_TEMPLATE_DIR "${PHOTOHEAD_ASSET_DIR}/template")
file(GLOB PHOTOHEAD_TEMPLATE_ANNOTATIONS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/annotations/*.json)
if(EXISTS ${PHOTOHEAD_TEMPLATE_SOURCE})
  set(outputs ${PHOTOHEAD_TEMPLATE_DIR}/head.obj ${PHOTOHEAD_TEMPLATE_DIR}/derivation.json
    ${PHOTOHEAD_TEMPLATE_DIR}/skin.png ${PHOTOHEAD_TEMPLATE_DIR}/eye.png)
  set(annotation_args)
  if(PHOTOHEAD_TEMPLATE_ANNOTATIONS)
    list(APPEND outputs ${PHOTOHEAD_TEMPLATE_DIR}/annotations.json)
    set(annotation_args --annotations ${CMAKE_CURRENT_SOURCE_DIR}/annotations)
  endif()
  add_custom_command(OUTPUT ${outputs}
    COMMAND photohead_derive_template --source ${PHOTOHEAD_TEMPLATE_SOURCE}
            --out ${PHOTOHEAD_TEMPLATE_DIR} ${annotation_args}
    DEPENDS photohead_derive_template ${PHOTOHEAD_TEMPLATE_SOURCE} ${PHOTOHEAD_TEMPLATE_ANNOTATIONS}
    COMMENT "Deriving the template head into ${PHOTOHEAD_TEMPLATE_DIR}"
    VERBATIM)
  add_custom_target(photohead_template_asset DEPENDS ${outputs})
else()
  add_custom_target(photohead_template_asset
    COMMAND ${CMAKE_COMMAND} -E echo "photohead: ${PHOTOHEAD_TEMPLATE_SOURCE} missing; run deploy/setup.sh"
    VERBATIM)
endif()
add_dependencies(photohead_head photohead_template_asset)

# The committed shape-model asset (derived from ICT-FaceKit by tools/shape_model) goes into the
# asset cache beside the template, where loadShapeModel() finds it.
set(PHOTOHEAD_SHAPE_MODEL ${CMAKE_CURRENT_SOURCE_DIR}/assets/shape_model.bin)
if(EXISTS ${PHOTOHEAD_SHAPE_MODEL})
  add_custom_command(OUTPUT ${PHOTOHEAD_ASSET_DIR}/shape_model/shape_model.bin
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${PHOTOHEAD_SHAPE_MODEL}
            ${PHOTOHEAD_ASSET_DIR}/shape_model/shape_model.bin
    DEPENDS ${PHOTOHEAD_SHAPE_MODEL}
    VERBATIM)
  add_custom_target(photohead_shape_model_asset
    DEPENDS ${PHOTOHEAD_ASSET_DIR}/shape_model/shape_model.bin)
  add_dependencies(photohead_head photohead_shape_model_asset)
endif()

# Renders of the template with its feature points (docs/template_front.png, _side.png).
add_executable(photohead_render_template render_template.cpp)
target_link_libraries(photohead_render_template PRIVATE photohead_flags photohead_head
  photohead_render photohead_opencv)
