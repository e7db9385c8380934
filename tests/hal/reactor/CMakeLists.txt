# The ReActor driver (hal/reactor, docs/reactor.md).
#  - reactor_codec_tests: the packet format alone; its own binary because it counts
#    allocations (the allocation counter replaces the allocator). Label: unit.
#  - reactor_umockdev_tests: the real libusb against a USB device emulated in the test
#    (usb_device_model, umockdev's C API), run under umockdev-wrapper, which preloads
#    umockdev's library so that /sys, /dev and the usbfs ioctls reach the testbed.
#    A few seconds; label unit (tools/setup-debian.sh installs umockdev).
add_executable(reactor_codec_tests reactor_codec_test.cpp)
target_link_libraries(reactor_codec_tests PRIVATE kata::hal_reactor kata::allocation_counter GTest::gtest_main
                      kata_warnings)
kata_discover_tests(reactor_codec_tests LABELS unit)

if(CMAKE_CROSSCOMPILING)
  # umockdev's preload library would have to be the target's, loaded by the
  # emulator into the guest process: not set up for cross builds.
  message(STATUS "reactor_umockdev_tests: not built in a cross build (needs the target's umockdev); "
                 "the codec tests still run")
  return()
endif()
pkg_check_modules(UMOCKDEV REQUIRED IMPORTED_TARGET umockdev-1.0)
find_program(KATA_UMOCKDEV_WRAPPER umockdev-wrapper REQUIRED)
# The device model, for this suite and for `kata run --source reactor` (tests/tools).
add_library(kata_test_usb_device_model STATIC usb_device_model.cpp)
target_link_libraries(kata_test_usb_device_model PUBLIC PkgConfig::UMOCKDEV kata::engine PRIVATE kata_warnings)
add_executable(reactor_umockdev_tests reactor_umockdev_test.cpp)
# The allocation counter probes the acquisition thread (operator new and, outside
# sanitizers, libusb's own C allocations).
target_link_libraries(reactor_umockdev_tests PRIVATE kata::hal_reactor kata_test_usb_device_model
                      kata::allocation_counter GTest::gtest_main kata_warnings)
add_test(NAME reactor_umockdev_tests COMMAND ${KATA_UMOCKDEV_WRAPPER} $<TARGET_FILE:reactor_umockdev_tests>)
set_tests_properties(reactor_umockdev_tests PROPERTIES LABELS "unit;hardware-emulation" TIMEOUT 300)
if(KATA_SANITIZE MATCHES "address")
  # The wrapper's LD_PRELOAD puts umockdev's library before the ASan runtime.
  set_tests_properties(reactor_umockdev_tests PROPERTIES ENVIRONMENT "ASAN_OPTIONS=verify_asan_link_order=0")
endif()
