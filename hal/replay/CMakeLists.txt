# Replay: any recording kata reads, played as a live MocapSource (kata run --source replay:FILE).
add_library(kata_hal_replay
  replay_source.cpp
)
add_library(kata::hal_replay ALIAS kata_hal_replay)
target_include_directories(kata_hal_replay PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_hal_replay PUBLIC kata::engine PRIVATE kata_warnings)
