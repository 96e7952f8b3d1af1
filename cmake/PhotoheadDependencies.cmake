# Every third-party dependency comes from Debian (deploy/setup.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d dnn objdetect photo face)
find_package(OpenImageIO REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Threads REQUIRED)

# OpenMesh ships no CMake config on Debian.
find_path(OPENMESH_INCLUDE_DIR OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh REQUIRED)
find_library(OPENMESH_CORE_LIBRARY OpenMeshCore REQUIRED)
add_library(OpenMesh::Core UNKNOWN IMPORTED)
set_target_properties(OpenMesh::Core PROPERTIES IMPORTED_LOCATION ${OPENMESH_CORE_LIBRARY}
  INTERFACE_INCLUDE_DIRECTORIES ${OPENMESH_INCLUDE_DIR} INTERFACE_COMPILE_DEFINITIONS _USE_MATH_DEFINES)

add_library(photohead_opencv INTERFACE)
target_link_libraries(photohead_opencv INTERFACE ${OpenCV_LIBS})
target_include_directories(photohead_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})

if(PHOTOHEAD_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(PHOTOHEAD_BUILD_BENCH)
  find_package(benchmark QUIET)
endif()
