# The web display's server over real TCP on loopback: HTTP answers and the WebSocket
# packets, received by civetweb's own client.
if(TARGET kata_hal_web)
  add_executable(hal_web_tests web_display_server_test.cpp)
  target_include_directories(hal_web_tests SYSTEM PRIVATE ${CIVETWEB_INCLUDE_DIR})
  target_link_libraries(hal_web_tests PRIVATE kata::hal_web ${CIVETWEB_LIBRARY} Threads::Threads GTest::gtest_main
                        kata_warnings)
  target_include_directories(hal_web_tests PRIVATE ${KATA_SOURCE_ROOT})
  kata_discover_tests(hal_web_tests LABELS unit)
endif()
