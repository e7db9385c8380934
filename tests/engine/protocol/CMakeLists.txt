# Wire formats of the pose link, the marker datagram and the control datagram, COBS
# framing, the stream decoder.
add_executable(protocol_tests
  pose_packet_test.cpp
  move_event_packet_test.cpp
  marker_datagram_test.cpp
  cobs_test.cpp
  pose_stream_test.cpp
  control_datagram_test.cpp
  no_allocation_test.cpp
  link_log_test.cpp
)
# The control datagram's tests check tags with the real HMAC-SHA256 (platform/linux);
# no_allocation_test counts with the allocation counter, which replaces the allocator.
target_link_libraries(protocol_tests PRIVATE kata::engine kata::hal_crypto kata::allocation_counter
                      GTest::gtest_main kata_warnings)
# The move-event test checks docs/protocol.md's example bytes against the encoder.
target_compile_definitions(protocol_tests PRIVATE KATA_DOCS_DIR="${KATA_SOURCE_ROOT}/docs")
kata_discover_tests(protocol_tests LABELS unit)
