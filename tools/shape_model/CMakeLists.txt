# Derives head/assets/shape_model.bin from ICT-FaceKit (reads ../shared only when run by hand).
add_executable(photohead_derive_shape_model derive_shape_model.cpp)
target_link_libraries(photohead_derive_shape_model PRIVATE photohead_flags photohead_head
  photohead_fitting photohead_core nlohmann_json::nlohmann_json)
