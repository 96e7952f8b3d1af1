photohead_add_test(services_test
  SOURCES batch_test.cpp
  LIBS photohead_services nlohmann_json::nlohmann_json)
