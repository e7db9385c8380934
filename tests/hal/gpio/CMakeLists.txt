# hal/gpio. hal_gpio_tests: the debouncer on simulated time and the --gpio spec (pure).
# hal_gpio_umockdev_tests: the real libgpiod (v1 or v2) against a GPIO character device that
# umockdev emulates in the test process (emulated_gpio_chip.cpp), run under
# umockdev-wrapper (its preload library); not on cross builds, where the host's
# preload cannot enter an emulated binary.
if(NOT TARGET kata_hal_gpio)
  message(STATUS "tests/hal/gpio: kata_hal_gpio is not built (no libgpiod): its tests are not built either")
  return()
endif()

add_executable(hal_gpio_tests
  button_debouncer_test.cpp
)
target_link_libraries(hal_gpio_tests PRIVATE kata::hal_gpio kata::hal_sim GTest::gtest_main kata_warnings)
kata_discover_tests(hal_gpio_tests LABELS unit)

pkg_check_modules(UMOCKDEV IMPORTED_TARGET umockdev-1.0>=0.17)
find_program(UMOCKDEV_WRAPPER umockdev-wrapper)
if(CMAKE_CROSSCOMPILING OR NOT UMOCKDEV_FOUND OR NOT UMOCKDEV_WRAPPER)
  message(STATUS "tests/hal/gpio: no umockdev (or a cross build): hal_gpio_umockdev_tests is not built")
  return()
endif()
# The emulated chip, for this suite and for `kata run --gpio` (tests/tools).
add_library(kata_test_gpio_emulation STATIC emulated_gpio_chip.cpp)
target_include_directories(kata_test_gpio_emulation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kata_test_gpio_emulation PUBLIC PkgConfig::UMOCKDEV GTest::gtest PRIVATE kata_warnings)
add_executable(hal_gpio_umockdev_tests
  libgpiod_gpio_test.cpp
)
target_link_libraries(hal_gpio_umockdev_tests PRIVATE kata::hal_gpio kata::hal_sim kata_test_gpio_emulation
                      GTest::gtest_main kata_warnings)
# The libgpiod version pkg-config finds here, as hal/gpio found it: the test checks the
# library loaded at run time is that one.
pkg_check_modules(LIBGPIOD_FOUND_FOR_TESTS REQUIRED libgpiod>=1.6)
target_compile_definitions(hal_gpio_umockdev_tests PRIVATE KATA_LIBGPIOD_VERSION="${LIBGPIOD_FOUND_FOR_TESTS_VERSION}")
if(KATA_SANITIZE MATCHES "address")
  # The wrapper's LD_PRELOAD puts umockdev's library before the ASan runtime, which ASan
  # refuses unless told (as for the ReActor test): one test for the whole binary, with
  # that check off, since test discovery cannot pass the environment.
  add_test(NAME hal_gpio_umockdev_tests COMMAND ${UMOCKDEV_WRAPPER} $<TARGET_FILE:hal_gpio_umockdev_tests>)
  set_tests_properties(hal_gpio_umockdev_tests PROPERTIES LABELS "unit;umockdev" TIMEOUT 300
                       ENVIRONMENT "ASAN_OPTIONS=verify_asan_link_order=0")
else()
  # gtest_discover_tests starts the binary (to list and to run each test) through the
  # target's emulator: here the preload wrapper.
  set_target_properties(hal_gpio_umockdev_tests PROPERTIES CROSSCOMPILING_EMULATOR "${UMOCKDEV_WRAPPER}")
  kata_discover_tests(hal_gpio_umockdev_tests LABELS unit umockdev TIMEOUT 60)
endif()

# The preload that lets a child process (the kata binary, tests/tools) use the chip
# emulated in its parent (emulated_gpio_handles.hpp). Built without sanitizers: it is
# preloaded into every process the test starts, the shell included.
add_library(kata_test_gpio_child_handles MODULE child_line_handles.cpp)
target_link_libraries(kata_test_gpio_child_handles PRIVATE kata_warnings)
if(KATA_SANITIZE)
  target_compile_options(kata_test_gpio_child_handles PRIVATE -fno-sanitize=all)
  target_link_options(kata_test_gpio_child_handles PRIVATE -fno-sanitize=all)
endif()
