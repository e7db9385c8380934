# The engine: the method, its vocabulary and the file readers. C++20 + Eigen (+ zlib
# for the tables CRC-32); it links no platform or device code (docs/architecture.md).
# Three libraries; engine/README.md says which folder goes where:
#  - kata_runtime: what a kiosk's firmware or a game runs each period: the vocabulary,
#    the tables reader and encoder, the frame step, recognisers, retrievers, the move
#    detector, the loop and the wire protocols. It includes nothing of the others (a
#    test checks: tests/layering/runtime_alone.cmake).
#  - kata_offline: what a workstation runs: the file readers and formatters, kinematics,
#    segmentation,
#    the objective, regression, alignment, training, synthetic actors and users.
#  - kata_kiosk: the kiosk, which trains at run time: the one library that links both.
# kata_engine links all three, for the tools and tests.
add_library(kata_runtime
  core/frame.cpp
  io/input_error.cpp
  io/byte_cursor.cpp
  tables/tables.cpp
  tables/actor_pose.cpp
  runtime/user_coordinates.cpp
  runtime/retriever.cpp
  runtime/frame_step.cpp
  runtime/motion_course.cpp
  runtime/reference_distances.cpp
  runtime/instant_matcher.cpp
  runtime/one_pass_dp.cpp
  runtime/smoothed_matcher.cpp
  runtime/recogniser.cpp
  runtime/recognition_metrics.cpp
  runtime/move_detector.cpp
  runtime/step_work.cpp
  loop/latency_histogram.cpp
  loop/periodic_timer.cpp
  loop/control_loop.cpp
  loop/sink_fanout.cpp
  loop/period_processor.cpp
  loop/label_mapped_source.cpp
  loop/loop_health.cpp
  protocol/crc32.cpp
  protocol/pose_packet.cpp
  protocol/marker_datagram.cpp
  protocol/cobs.cpp
  protocol/pose_stream.cpp
  protocol/move_event_packet.cpp
  protocol/link_log.cpp
  protocol/control_datagram.cpp
)
add_library(kata_offline
  core/recording.cpp
  core/resample.cpp
  io/text_cursor.cpp
  io/c3d.cpp
  io/c3d_writer.cpp
  io/asf_amc.cpp
  io/bvh.cpp
  io/trc.cpp
  io/csv.cpp
  io/read_recording.cpp
  kinematics/skeleton.cpp
  synth/minimum_jerk_actor.cpp
  synth/synthetic_user.cpp
  method/marker_groups.cpp
  method/found_groups.cpp
  method/segmentation.cpp
  method/objective.cpp
  method/regression.cpp
  method/body_size_reference.cpp
  method/training.cpp
  method/evaluation.cpp
  method/alignment.cpp
  method/training_matrix.cpp
)
add_library(kata_kiosk
  kiosk/kiosk_options.cpp
  kiosk/kiosk_machine.cpp
  kiosk/calibration_trainer.cpp
  kiosk/kiosk_processor.cpp
)
add_library(kata_engine INTERFACE)
add_library(kata::runtime ALIAS kata_runtime)
add_library(kata::offline ALIAS kata_offline)
add_library(kata::kiosk ALIAS kata_kiosk)
add_library(kata::engine ALIAS kata_engine)
# Installed as kata::runtime (find_package(kata), or pkg-config kata-runtime): headers
# under <prefix>/include/kata, included as "engine/...", as in this tree.
include(GNUInstallDirs)
set(KATA_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/kata)
target_include_directories(kata_runtime PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>
                                               $<INSTALL_INTERFACE:${KATA_INSTALL_INCLUDEDIR}>)
# kata_warnings is ours alone: BUILD_INTERFACE keeps it out of the installed package
# (a static library's private links are exported as $<LINK_ONLY:...>).
target_link_libraries(kata_runtime PUBLIC Eigen3::Eigen PRIVATE ZLIB::ZLIB $<BUILD_INTERFACE:kata_warnings>)
target_link_libraries(kata_offline PUBLIC kata_runtime PRIVATE kata_warnings)
target_link_libraries(kata_kiosk PUBLIC kata_offline PRIVATE kata_warnings)
target_link_libraries(kata_engine INTERFACE kata_kiosk)
# The distance kernel ends each block of reference frames with a loop of square roots:
# -fopenmp-simd lets its `omp simd` pragma vectorise it (no OpenMP runtime, no threads),
# and -fno-math-errno lets sqrt be the vector instruction (nothing there reads errno).
set_source_files_properties(runtime/reference_distances.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd;-fno-math-errno")
# The recognisers' minimum searches over all reference frames are `omp simd` reductions.
set_source_files_properties(runtime/smoothed_matcher.cpp runtime/one_pass_dp.cpp PROPERTIES COMPILE_OPTIONS -fopenmp-simd)

# ---- The installed package: kata as a library (docs/architecture.md, "Embedding kata").
# The public header set is engine/kata.hpp and exactly the headers it includes,
# transitively; tests/package checks that the installed tree holds that closure and
# nothing else, and builds a consumer against it.
set(KATA_PUBLIC_HEADERS
  kata.hpp
  core/frame.hpp
  io/input_error.hpp
  loop/control_loop.hpp
  loop/counters.hpp
  loop/period_processor.hpp
  loop/latency_histogram.hpp
  loop/periodic_timer.hpp
  loop/spsc_queue.hpp
  ports/clock.hpp
  ports/gpio.hpp
  ports/mocap_source.hpp
  ports/pose_sink.hpp
  protocol/cobs.hpp
  protocol/marker_datagram.hpp
  protocol/move_event_packet.hpp
  protocol/pose_packet.hpp
  protocol/pose_stream.hpp
  runtime/frame_step.hpp
  runtime/move_detector.hpp
  runtime/move_event.hpp
  runtime/pose_output.hpp
  runtime/recogniser.hpp
  runtime/retriever.hpp
  tables/tables.hpp
)
foreach(_header IN LISTS KATA_PUBLIC_HEADERS)
  cmake_path(GET _header PARENT_PATH _folder)
  install(FILES ${_header} DESTINATION ${KATA_INSTALL_INCLUDEDIR}/engine/${_folder} COMPONENT development)
endforeach()

set_target_properties(kata_runtime PROPERTIES EXPORT_NAME runtime)
install(TARGETS kata_runtime EXPORT kataTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
set(KATA_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/kata)
install(EXPORT kataTargets NAMESPACE kata:: DESTINATION ${KATA_CMAKE_INSTALL_DIR} COMPONENT development)
include(CMakePackageConfigHelpers)
configure_package_config_file(${KATA_SOURCE_ROOT}/cmake/kataConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/kataConfig.cmake
                              INSTALL_DESTINATION ${KATA_CMAKE_INSTALL_DIR})
# 0.x: a minor version may change the interface, so only the same minor is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/kataConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kataConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/kataConfigVersion.cmake
        DESTINATION ${KATA_CMAKE_INSTALL_DIR} COMPONENT development)
# pkg-config kata-runtime, for builds that are not CMake's. Relocatable: the prefix is
# found from the .pc file's own folder, so `cmake --install --prefix DIR` works too.
set(KATA_PKGCONFIG_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
cmake_path(RELATIVE_PATH CMAKE_INSTALL_PREFIX BASE_DIRECTORY ${CMAKE_INSTALL_PREFIX}/${KATA_PKGCONFIG_INSTALL_DIR}
           OUTPUT_VARIABLE KATA_PKGCONFIG_TO_PREFIX)
configure_file(${KATA_SOURCE_ROOT}/cmake/kata-runtime.pc.in ${CMAKE_CURRENT_BINARY_DIR}/kata-runtime.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kata-runtime.pc DESTINATION ${KATA_PKGCONFIG_INSTALL_DIR}
        COMPONENT development)
