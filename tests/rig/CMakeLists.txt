photohead_add_test(rig_test
  SOURCES fap_table_test.cpp library_test.cpp fap_stream_test.cpp face_rig_test.cpp talking_head_test.cpp
          synthetic_head.cpp
  LIBS photohead_rig)
photohead_add_test(rig_gltf_test
  SOURCES rig_gltf_test.cpp synthetic_head.cpp
  LIBS photohead_rig photohead_gltf)
