include(GoogleTest)

# photohead_add_test(NAME SOURCES ... LIBS ...): one gtest binary, tests discovered by ctest.
function(photohead_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE photohead_flags ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PHOTOHEAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PHOTOHEAD_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "PHOTOHEAD_ASSET_DIR=${PHOTOHEAD_ASSET_DIR}")
endfunction()

# Each module's tests mirror its source folder; folders appear as modules land.
foreach(dir core head render gltf synth landmarks fitting texturing rig services api)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
