# OptiTrack NatNet (hal/natnet, docs/sources.md).
#  - natnet_codec_tests: the decoder on generated packets (label unit) and on the real
#    Motive 2.1 packets of ../shared/data/natnet (label realdata); its own binary
#    because it counts allocations.
add_executable(natnet_codec_tests natnet_codec_test.cpp)
target_link_libraries(natnet_codec_tests PRIVATE kata::hal_natnet_codec kata_test_support kata::allocation_counter
                      GTest::gtest_main kata_warnings)
kata_discover_tests(natnet_codec_tests LABELS unit TEST_FILTER "-NatNetRealPackets.*")
add_test(NAME NatNetRealPackets COMMAND natnet_codec_tests --gtest_filter=NatNetRealPackets.*)
set_tests_properties(NatNetRealPackets PROPERTIES LABELS realdata)

#  - kata_test_natnet_server: a NatNet server made of those real packets (a thread of
#    the test process), for the source's tests and the kata run / record tests.
#  - natnet_source_tests: NatNetSource against it over real sockets (multicast on the
#    loopback interface, unicast). Label realdata. Motive's data port 1511 is fixed by
#    the real server info, so every test that streams holds RESOURCE_LOCK natnet_data_port.
add_library(kata_test_natnet_server STATIC natnet_test_server.cpp)
target_link_libraries(kata_test_natnet_server PUBLIC Threads::Threads PRIVATE kata_warnings)
target_include_directories(kata_test_natnet_server PUBLIC ${KATA_SOURCE_ROOT})
add_executable(natnet_source_tests natnet_source_test.cpp)
target_link_libraries(natnet_source_tests PRIVATE kata::hal_natnet kata_test_natnet_server kata_test_support
                      kata::platform kata::allocation_counter GTest::gtest_main kata_warnings)
kata_discover_tests(natnet_source_tests LABELS realdata TIMEOUT 120 RESOURCE_LOCK natnet_data_port)
