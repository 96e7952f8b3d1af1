if(TARGET photohead_synth)
  photohead_add_test(synth_test SOURCES synth_test.cpp LIBS photohead_synth photohead_head photohead_render)
endif()
