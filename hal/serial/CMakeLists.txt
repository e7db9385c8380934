# Serial adapter: the pose sink over a termios device (COBS frames ended by 0x00).
add_library(kata_hal_serial
  serial_line.cpp
  serial_pose_sink.cpp
)
add_library(kata::hal_serial ALIAS kata_hal_serial)
target_link_libraries(kata_hal_serial PUBLIC kata::engine PRIVATE kata_warnings)
