photohead_add_test(core_test
  SOURCES error_test.cpp mesh_test.cpp image_test.cpp camera_test.cpp landmarks_test.cpp
    levenberg_marquardt_test.cpp
  LIBS photohead_core)
