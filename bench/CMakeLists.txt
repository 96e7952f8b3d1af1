# Benchmark programs; bench/run NAME is the entry point.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fitting/CMakeLists.txt)
  add_subdirectory(fitting)
endif()
