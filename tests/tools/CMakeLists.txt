# Tests of the `kata` command line, run as a user would run it (a child process).
add_executable(kata_cli_tests kata_cli_test.cpp marker_sets_test.cpp power_cut_test.cpp)
target_link_libraries(kata_cli_tests PRIVATE kata_test_support nlohmann_json::nlohmann_json GTest::gtest_main kata_warnings)
# A cross build runs the tests under the emulator (toolchain/); the kata the test starts
# as a child process needs it too.
list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " _kata_emulator)
target_compile_definitions(kata_cli_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                                                  KATA_EMULATOR="${_kata_emulator}"
                                                  KATA_SOURCE_DIR="${KATA_SOURCE_ROOT}")
add_dependencies(kata_cli_tests kata)
kata_discover_tests(kata_cli_tests LABELS cli realdata)

# The frame step measured through `kata eval`'s own evaluation (tools/eval/eval_run) on
# real recordings; a binary of its own because kata_eval carries the allocation
# counter (tools/instrument/allocation_counter), which replaces the allocator.
add_executable(kata_eval_realdata_tests eval_realdata_test.cpp)
target_link_libraries(kata_eval_realdata_tests PRIVATE kata_eval kata_test_support GTest::gtest_main kata_warnings)
kata_discover_tests(kata_eval_realdata_tests LABELS realdata)

# `kata run` end to end on loopback UDP and a pty pair, with real recordings.
add_executable(kata_run_tests kata_run_test.cpp)
target_link_libraries(kata_run_tests PRIVATE kata_test_support Threads::Threads GTest::gtest_main kata_warnings)
target_compile_definitions(kata_run_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                                                  KATA_EMULATOR="${_kata_emulator}")
add_dependencies(kata_run_tests kata)
kata_discover_tests(kata_run_tests LABELS cli realdata)

# `kata run` against emulated devices, end to end: the kata binary, a child process,
# drives the real libgpiod against the GPIO chip (tests/hal/gpio) and the real libusb
# against the ReActor device model (tests/hal/reactor) that umockdev emulates in this
# test, so this binary runs under umockdev-wrapper and its child inherits the preload.
if(TARGET kata_test_gpio_emulation AND TARGET kata_test_gpio_child_handles AND TARGET kata_test_usb_device_model
   AND TARGET kata_hal_reactor)
  add_executable(kata_run_umockdev_tests kata_run_umockdev_test.cpp)
  target_link_libraries(kata_run_umockdev_tests PRIVATE kata::platform kata_test_gpio_emulation kata_test_usb_device_model
                        kata::hal_reactor kata_test_support Threads::Threads GTest::gtest_main kata_warnings)
  target_compile_definitions(kata_run_umockdev_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                             KATA_EMULATOR="${_kata_emulator}"
                             KATA_GPIO_CHILD_PRELOAD="$<TARGET_FILE:kata_test_gpio_child_handles>")
  add_dependencies(kata_run_umockdev_tests kata kata_test_gpio_child_handles)
  if(KATA_SANITIZE MATCHES "address")
    # As hal_gpio_umockdev_tests: umockdev's preload comes before the ASan runtime.
    add_test(NAME kata_run_umockdev_tests COMMAND ${UMOCKDEV_WRAPPER} $<TARGET_FILE:kata_run_umockdev_tests>)
    set_tests_properties(kata_run_umockdev_tests PROPERTIES LABELS "cli;umockdev" TIMEOUT 300
                         ENVIRONMENT "ASAN_OPTIONS=verify_asan_link_order=0")
  else()
    set_target_properties(kata_run_umockdev_tests PROPERTIES CROSSCOMPILING_EMULATOR "${UMOCKDEV_WRAPPER}")
    kata_discover_tests(kata_run_umockdev_tests LABELS cli umockdev TIMEOUT 120)
  endif()
else()
  message(STATUS "tests/tools: no GPIO or USB emulation (libgpiod, libusb or umockdev missing, or a cross build): "
                 "kata_run_umockdev_tests is not built")
endif()

# `kata bench` on a real recording through the real loop and loopback UDP: the JSON
# report's fields and their consistency, never wall-clock figures.
add_executable(kata_bench_tests kata_bench_test.cpp)
target_link_libraries(kata_bench_tests PRIVATE kata_test_support nlohmann_json::nlohmann_json GTest::gtest_main kata_warnings)
target_compile_definitions(kata_bench_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                                                    KATA_EMULATOR="${_kata_emulator}")
add_dependencies(kata_bench_tests kata)
kata_discover_tests(kata_bench_tests LABELS cli realdata)

# The picture module (tools/picture): canvas, text, PNG, stick figures.
add_executable(kata_picture_tests picture/picture_test.cpp)
target_link_libraries(kata_picture_tests PRIVATE kata_picture kata_test_support GTest::gtest_main kata_warnings)
kata_discover_tests(kata_picture_tests LABELS unit)

# The strip of `kata render` (tools/eval/render_strip) on generated data, and on a
# held-back HDM05 user's real kick (second acceptance).
add_executable(kata_render_strip_tests render_strip_test.cpp)
target_link_libraries(kata_render_strip_tests PRIVATE kata_render GTest::gtest_main kata_warnings)
kata_discover_tests(kata_render_strip_tests LABELS unit)
add_executable(kata_render_realdata_tests render_realdata_test.cpp)
target_link_libraries(kata_render_realdata_tests PRIVATE kata_render kata_test_support GTest::gtest_main kata_warnings)
kata_discover_tests(kata_render_realdata_tests LABELS realdata)

# `kata render` as a user runs it: the PNG, the printed table, bad input by name.
add_executable(kata_render_tests kata_render_test.cpp)
target_link_libraries(kata_render_tests PRIVATE kata_picture kata_test_support GTest::gtest_main kata_warnings)
target_compile_definitions(kata_render_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                                                     KATA_EMULATOR="${_kata_emulator}")
add_dependencies(kata_render_tests kata)
kata_discover_tests(kata_render_tests LABELS cli realdata)
# `kata control` end to end: the binary signs and sends, the control port kata run wires
# (tools/run/control_port) receives in the test.
add_executable(kata_control_tests kata_control_test.cpp ${KATA_SOURCE_ROOT}/tools/run/control_port.cpp)
target_link_libraries(kata_control_tests PRIVATE kata::hal_net kata::hal_crypto kata::platform GTest::gtest_main kata_warnings)
target_compile_definitions(kata_control_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                                                      KATA_EMULATOR="${_kata_emulator}")
add_dependencies(kata_control_tests kata)
kata_discover_tests(kata_control_tests LABELS cli)
# `kata run --config`: the TOML configuration through the command line's own options.
add_executable(kata_config_tests kata_config_test.cpp)
target_link_libraries(kata_config_tests PRIVATE GTest::gtest_main kata_warnings)
target_include_directories(kata_config_tests PRIVATE ${KATA_SOURCE_ROOT})
target_compile_definitions(kata_config_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                                                     KATA_EMULATOR="${_kata_emulator}"
                                                     KATA_EXAMPLE_CONFIG="${KATA_SOURCE_ROOT}/tools/service/kata.toml")
add_dependencies(kata_config_tests kata)
kata_discover_tests(kata_config_tests LABELS cli)

# `kata run` under a service manager: the notification protocol (READY, STATUS,
# WATCHDOG, STOPPING) read from the socket the test binds, the status line over UDP and
# into a journal socket the test binds.
add_executable(kata_service_tests kata_service_test.cpp)
target_link_libraries(kata_service_tests PRIVATE kata_test_support kata::platform Threads::Threads GTest::gtest_main kata_warnings)
target_compile_definitions(kata_service_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                                                      KATA_EMULATOR="${_kata_emulator}"
                                                      KATA_SOURCE_ROOT="${KATA_SOURCE_ROOT}")
# A ReActor absent at start under the service protocol: its codec's marker labels.
if(TARGET kata_hal_reactor)
  target_link_libraries(kata_service_tests PRIVATE kata_hal_reactor)
  target_compile_definitions(kata_service_tests PRIVATE KATA_WITH_REACTOR=1)
endif()
add_dependencies(kata_service_tests kata)
kata_discover_tests(kata_service_tests LABELS cli realdata)
# kata display: its pictures and packet rules in-process, and end to end (kata run ->
# loopback UDP -> kata display --headless; corrupted streams over UDP and a pty).
add_executable(kata_display_unit_tests display/pose_frame_test.cpp)
target_link_libraries(kata_display_unit_tests PRIVATE kata_display kata_test_support kata::allocation_counter
                      GTest::gtest_main kata_warnings)
kata_discover_tests(kata_display_unit_tests LABELS unit)
add_executable(kata_display_tests kata_display_test.cpp)
target_link_libraries(kata_display_tests PRIVATE kata_display kata_test_support ZLIB::ZLIB Threads::Threads
                      GTest::gtest_main kata_warnings)
target_compile_definitions(kata_display_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                                                      KATA_EMULATOR="${_kata_emulator}")
add_dependencies(kata_display_tests kata)
kata_discover_tests(kata_display_tests LABELS cli realdata)

# `kata record` and `kata run` on a live NatNet stream: the server made of the real
# Motive packets (tests/hal/natnet) in this process, kata a child. Motive's data port
# 1511 is fixed by the real server info: RESOURCE_LOCK natnet_data_port.
if(TARGET kata_test_natnet_server)
  add_executable(kata_natnet_tests kata_natnet_test.cpp)
  target_link_libraries(kata_natnet_tests PRIVATE kata_test_natnet_server kata_test_support kata::platform GTest::gtest_main
                        kata_warnings)
  target_compile_definitions(kata_natnet_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                                                       KATA_EMULATOR="${_kata_emulator}")
  add_dependencies(kata_natnet_tests kata)
  kata_discover_tests(kata_natnet_tests LABELS cli realdata RESOURCE_LOCK natnet_data_port)
endif()

# `kata run` with several sinks at once (docs/display.md): UDP, OSC with liblo's oscdump
# as the receiver (liblo-tools) and the web display in a real headless chromium
# (chromium-headless-shell) driven over the DevTools protocol.
if(TARGET kata_web_display AND TARGET kata_hal_osc)
  find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
  add_executable(kata_sinks_tests kata_sinks_test.cpp)
  target_link_libraries(kata_sinks_tests PRIVATE kata_test_support kata_picture OpenSSL::Crypto
                        nlohmann_json::nlohmann_json Threads::Threads GTest::gtest_main kata_warnings)
  target_compile_definitions(kata_sinks_tests PRIVATE KATA_EXECUTABLE="$<TARGET_FILE:kata>"
                                                      KATA_EMULATOR="${_kata_emulator}")
  add_dependencies(kata_sinks_tests kata)
  kata_discover_tests(kata_sinks_tests LABELS cli realdata)
endif()

# An hour of play, shortened: tools/soak.sh 120 on this build's kata (docs/service.md,
# "Soak"). Outside the test command (labels soak and long, which the presets leave out):
#   ctest --preset dev -L soak        or the full hour: tools/soak.sh 3600
add_test(NAME Soak120 COMMAND ${KATA_SOURCE_ROOT}/tools/soak.sh 120 ${CMAKE_BINARY_DIR})
set_tests_properties(Soak120 PROPERTIES LABELS "soak;long;realdata" TIMEOUT 600 RUN_SERIAL ON)

# tools/cross/compare_eval.awk, what tools/cross-check.sh judges aarch64's evaluation by:
# it passes a last-digit rounding step and fails every other difference.
add_test(NAME CrossCompareEval COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare_eval_test.sh ${KATA_SOURCE_ROOT})
set_tests_properties(CrossCompareEval PROPERTIES LABELS unit TIMEOUT 60)
