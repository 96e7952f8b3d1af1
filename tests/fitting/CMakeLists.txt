photohead_add_test(fitting_test
  SOURCES fit_test.cpp fit_stages_test.cpp inner_parts_test.cpp model_fit_test.cpp
          model_fit_camera_test.cpp occluding_contour_test.cpp
  LIBS photohead_fitting photohead_render photohead_core photohead_head)
