# Benchmark programs; bench/run NAME (bench/NAME.sh) is the entry point. Each lives in
# bench/NAME/ and builds into build/bench/NAME/.
# Benchmarks, like tests, may include any folder's headers (and bench/ helpers).
include_directories(${PROJECT_SOURCE_DIR})
add_subdirectory(fitting)
add_subdirectory(e2e)
add_subdirectory(realistic)
add_subdirectory(profile)
add_subdirectory(landmarks)
add_subdirectory(detection)
add_subdirectory(render)
add_subdirectory(texturing)
# dlib (Debian libdlib-dev) serves only as the reference detector of bench/run convention.
find_package(dlib QUIET)
if(dlib_FOUND)
  add_subdirectory(convention)
endif()
