# Simulated backends for every engine port: a clock that moves only when told, a
# source that plays a Recording or a generator with scripted gaps, a sink that keeps
# the packets, GPIO lines a test sets and reads. They let the whole loop run in a test
# with simulated time (docs/architecture.md).
add_library(kata_hal_sim
  simulated_clock.cpp
  simulated_source.cpp
  recording_sink.cpp
)
add_library(kata::hal_sim ALIAS kata_hal_sim)
target_include_directories(kata_hal_sim PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_hal_sim PUBLIC kata::engine PRIVATE kata_warnings)
