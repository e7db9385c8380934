# The tools, a folder per family (tools/README.md):
#   instrument/  the process's allocation counter (kata eval, kata bench, the tests)
#   eval/        the evaluation of kata eval and the pictures of its results (render
#                strip, segmentation plot, SVG)
#   picture/     the canvas those pictures and kata display draw on
#   train/       kata train's plan
#   run/         kata run's composition root: sources, sinks, threads, the control port,
#                the service status and the TOML configuration
#   bench/       kata bench's machinery: the bare loop, the bootstrap, the loopback receiver,
#                the run record (date, machine, build, command)
#   display/     kata display's pose frames, intake and window
#   cli/         the command line: main and one file per command
#   service/     the systemd unit, udev rule, sysusers file and the .deb
#   measure/     scripts that make the figures of docs/ (not built)

# ---- instrument/: the process's heap allocation counter (allocation_counter.hpp).
# It replaces operator new and, with glibc outside sanitizers, interposes the malloc
# family of every binary that calls it (kata eval and bench, the zero-allocation tests);
# its own library, so only the binaries that count carry the replacement.
add_library(kata_allocation_counter STATIC instrument/allocation_counter.cpp)
add_library(kata::allocation_counter ALIAS kata_allocation_counter)
target_include_directories(kata_allocation_counter PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_allocation_counter PRIVATE kata_warnings)

# ---- eval/: the evaluation `kata eval` runs, a library so that tests measure through
# the same code; it counts the steps' allocations with the allocation counter.
add_library(kata_eval STATIC eval/eval_run.cpp eval/person_out.cpp)
target_include_directories(kata_eval PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_eval PUBLIC kata::engine kata::allocation_counter PRIVATE kata_warnings)

# ---- picture/: a canvas with antialiased strokes, text through FreeType (the face
# found by fontconfig), PNG through libpng, stick figures of the marker groups.
find_package(Freetype REQUIRED)
find_package(Fontconfig REQUIRED)
find_package(PNG REQUIRED)
add_library(kata_picture STATIC
  picture/canvas.cpp
  picture/text.cpp
  picture/png.cpp
  picture/stick_figure.cpp
)
target_include_directories(kata_picture PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_picture PUBLIC kata::engine PRIVATE kata::platform Freetype::Freetype Fontconfig::Fontconfig PNG::PNG kata_warnings)

# The strip of `kata render` (the paper's Figures 6-8), a library so that tests check
# the picture the command writes; and the segmentation plot and SVG of kata segment.
add_library(kata_render STATIC eval/render_strip.cpp)
target_include_directories(kata_render PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_render PUBLIC kata_eval kata_picture kata::engine PRIVATE kata_warnings)

# ---- train/: the training plan (kata train): its reader, its settings table and
# training from it; a library so that the tests train their tables through the same code.
add_library(kata_plan STATIC train/plan.cpp)
target_include_directories(kata_plan PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_plan PUBLIC kata::engine PRIVATE tomlplusplus::tomlplusplus kata_warnings)

# ---- run/: a command's TOML configuration through its own CLI11 options (kata run
# --config); a library so that the fuzz target parses through the same code.
add_library(kata_config STATIC run/config_file.cpp run/marker_map.cpp)
target_include_directories(kata_config PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_config PUBLIC kata::engine CLI11::CLI11 PRIVATE tomlplusplus::tomlplusplus kata_warnings)

# ---- bench/: what kata bench measures with beside the engine: the bare periodic loop
# (the floor the control loop is compared with), the bootstrap of ratios, and the
# receiving end of the loopback link. Nothing in engine/ uses them.
find_package(Threads REQUIRED)
add_library(kata_bench STATIC
  bench/bare_periodic_loop.cpp
  bench/window_bootstrap.cpp
  bench/loopback_receiver.cpp
  bench/run_record.cpp
)
target_include_directories(kata_bench PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_bench PUBLIC kata::engine kata::hal_net Threads::Threads nlohmann_json::nlohmann_json
                      PRIVATE kata_warnings)
# The build a run record names (tools/bench/run_record.cpp); the version is project()'s,
# as `kata --version` says it.
target_compile_definitions(kata_bench PRIVATE KATA_VERSION="${PROJECT_VERSION}"
                           KATA_BUILD_TYPE="$<IF:$<BOOL:${CMAKE_BUILD_TYPE}>,${CMAKE_BUILD_TYPE},unspecified>")

# ---- display/: kata display (docs/display.md): the pose frames and the packet intake
# (no SDL: the headless PNG path and the tests use them alone), and the SDL2 window,
# built only when SDL2 is found (libsdl2-dev); without it kata display runs headless only.
add_library(kata_display STATIC
  display/pose_frame.cpp
  display/display_intake.cpp
)
target_include_directories(kata_display PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_display PUBLIC kata_picture kata::engine PRIVATE kata_warnings)

# ---- cli/ (+ run/): the `kata` command line, the composition root wiring engine, hal
# and platform.
add_executable(kata
  cli/main.cpp
  cli/recording_options.cpp
  cli/step_options.cpp
  cli/option_checks.cpp
  cli/cmd_inspect.cpp
  cli/cmd_convert.cpp
  cli/cmd_synth.cpp
  cli/cmd_demo.cpp
  cli/cmd_segment.cpp
  cli/cmd_train.cpp
  cli/cmd_eval.cpp
  cli/cmd_run.cpp
  cli/cmd_record.cpp
  cli/cmd_send.cpp
  send/natnet_server.cpp
  cli/cmd_bench.cpp
  cli/cmd_render.cpp
  cli/cmd_control.cpp
  cli/cmd_display.cpp
  eval/segment_plot.cpp
  eval/svg.cpp
  eval/eval_sequence.cpp
  run/engine_runtime.cpp
  run/deferred_source.cpp
  run/service_status.cpp
  run/control_port.cpp
)
# `kata --version`: project()'s version, the one place it is written.
target_compile_definitions(kata PRIVATE KATA_VERSION="${PROJECT_VERSION}")
target_link_libraries(kata PRIVATE kata_eval kata_config kata_plan kata_render kata_picture kata_bench kata_display
                      kata::engine CLI11::CLI11 nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus kata_warnings)
# kata run wires the adapters; the optional ones (USB, GPIO) only when their library
# was found, and the command says so when asked for one that is missing.
target_link_libraries(kata PRIVATE kata::platform kata::hal_net kata::hal_serial kata::hal_replay kata::hal_natnet)
# kata control signs with libcrypto's HMAC-SHA256; the control port's receiver checks with it.
target_link_libraries(kata PRIVATE kata::hal_crypto)
if(TARGET kata_hal_reactor)
  target_link_libraries(kata PRIVATE kata_hal_reactor)
  target_compile_definitions(kata PRIVATE KATA_WITH_REACTOR=1)
endif()
if(TARGET kata_hal_gpio)
  target_link_libraries(kata PRIVATE kata_hal_gpio)
  target_compile_definitions(kata PRIVATE KATA_WITH_GPIO=1)
endif()
if(TARGET kata_hal_osc)
  target_link_libraries(kata PRIVATE kata_hal_osc)
  target_compile_definitions(kata PRIVATE KATA_WITH_OSC=1)
endif()
# The reference web display (docs/display.md): its page compiled in, /actor.json from
# the tables, served by the WebSocket sink (hal/web).
include(GNUInstallDirs)
if(TARGET kata_hal_web)
  set(_web_files index.html kata-display.js)
  set(_web_sources ${_web_files})
  list(TRANSFORM _web_sources PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/web/")
  add_custom_command(
    OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp"
    COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/web -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
            "-DFILES=${_web_files}" -P ${CMAKE_CURRENT_SOURCE_DIR}/web/embed_web_assets.cmake
    DEPENDS ${_web_sources} web/embed_web_assets.cmake
    COMMENT "Embedding the web display's files"
    VERBATIM)
  add_library(kata_web_display STATIC web/actor_json.cpp "${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp")
  target_include_directories(kata_web_display PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
  target_link_libraries(kata_web_display PUBLIC kata_hal_web kata_picture PRIVATE nlohmann_json::nlohmann_json)
  target_link_libraries(kata PRIVATE kata_web_display)
  target_compile_definitions(kata PRIVATE KATA_WITH_WEB=1)
  install(FILES ${_web_sources} DESTINATION ${CMAKE_INSTALL_DATADIR}/kata/web COMPONENT runtime)
endif()
find_package(SDL2 QUIET)
if(TARGET SDL2::SDL2)
  add_library(kata_display_window STATIC display/display_window.cpp)
  target_link_libraries(kata_display_window PUBLIC kata_picture PRIVATE SDL2::SDL2 kata_warnings)
  target_link_libraries(kata PRIVATE kata_display_window)
  target_compile_definitions(kata PRIVATE KATA_WITH_SDL2=1)
else()
  message(STATUS "tools: SDL2 not found (libsdl2-dev): kata display is built headless only")
endif()

include(GNUInstallDirs)
install(TARGETS kata RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)

# ---- service/
add_subdirectory(service)
