# The OSC sink over real UDP on loopback, its datagrams parsed by liblo itself.
if(TARGET kata_hal_osc)
  pkg_check_modules(LIBLO_TEST REQUIRED IMPORTED_TARGET liblo)
  add_executable(hal_osc_tests osc_sink_test.cpp)
  target_link_libraries(hal_osc_tests PRIVATE kata::hal_osc kata::allocation_counter PkgConfig::LIBLO_TEST
                        GTest::gtest_main kata_warnings)
  target_include_directories(hal_osc_tests PRIVATE ${KATA_SOURCE_ROOT})
  kata_discover_tests(hal_osc_tests LABELS unit)
endif()
