# The engine: the method, its vocabulary and the file readers. C++20 + Eigen (+ zlib
# for the tables CRC-32):
# it links no platform or device code (see docs/architecture.md).
add_library(kata_engine
  core/recording.cpp
  core/resample.cpp
  io/input_error.cpp
  io/byte_cursor.cpp
  io/text_cursor.cpp
  io/c3d.cpp
  io/asf_amc.cpp
  io/bvh.cpp
  io/trc.cpp
  io/csv.cpp
  io/read_recording.cpp
  io/atomic_file.cpp
  kinematics/skeleton.cpp
  synth/minimum_jerk_actor.cpp
  synth/synthetic_user.cpp
  method/marker_groups.cpp
  method/segmentation.cpp
  method/objective.cpp
  method/regression.cpp
  tables/tables.cpp
  method/user_coordinates.cpp
  method/training.cpp
  method/evaluation.cpp
  method/alignment.cpp
  runtime/retriever.cpp
  runtime/frame_step.cpp
  runtime/reference_distances.cpp
  runtime/instant_matcher.cpp
  runtime/one_pass_dp.cpp
  runtime/smoothed_matcher.cpp
  runtime/recogniser.cpp
  runtime/recognition_metrics.cpp
  loop/latency_histogram.cpp
  loop/periodic_timer.cpp
  loop/bare_periodic_loop.cpp
  loop/control_loop.cpp
  loop/label_mapped_source.cpp
  protocol/crc32.cpp
  protocol/pose_packet.cpp
  protocol/marker_datagram.cpp
  protocol/cobs.cpp
  protocol/pose_stream.cpp
  protocol/link_log.cpp
)
add_library(kata::engine ALIAS kata_engine)
target_include_directories(kata_engine PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_engine PUBLIC Eigen3::Eigen PRIVATE ZLIB::ZLIB kata_warnings)
# The distance kernel's loop over markers is a floating-point reduction: -fopenmp-simd
# lets its `omp simd` pragma vectorise it (no OpenMP runtime, no threads).
set_source_files_properties(runtime/reference_distances.cpp PROPERTIES COMPILE_OPTIONS -fopenmp-simd)
