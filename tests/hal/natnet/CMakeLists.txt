# OptiTrack NatNet (hal/natnet, docs/sources.md).
#  - natnet_codec_tests: the decoder on generated packets (label unit) and on the real
#    Motive 2.1 packets of ../shared/data/natnet (label realdata); its own binary
#    because it counts allocations.
add_executable(natnet_codec_tests natnet_codec_test.cpp)
target_link_libraries(natnet_codec_tests PRIVATE kata::hal_natnet_codec kata_test_support kata::allocation_counter
                      GTest::gtest_main kata_warnings)
gtest_discover_tests(natnet_codec_tests TEST_FILTER "-NatNetRealPackets.*" PROPERTIES LABELS unit
                     DISCOVERY_TIMEOUT 60)
add_test(NAME NatNetRealPackets COMMAND natnet_codec_tests --gtest_filter=NatNetRealPackets.*)
set_tests_properties(NatNetRealPackets PROPERTIES LABELS realdata)
