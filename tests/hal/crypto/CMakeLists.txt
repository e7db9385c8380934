# The control datagram's crypto (hal/crypto: HMAC-SHA256, the key file). A binary of
# its own: it replaces OpenSSL's allocator before main to count its allocations.
add_executable(hal_crypto_tests
  hmac_sha256_test.cpp
  control_key_test.cpp
)
target_link_libraries(hal_crypto_tests PRIVATE kata::hal_crypto GTest::gtest_main kata_warnings)
kata_discover_tests(hal_crypto_tests LABELS unit)
