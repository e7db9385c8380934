# The control datagram's crypto, an adapter for the ControlMac port
# (engine/protocol/control_datagram.hpp): HMAC-SHA256 by OpenSSL's libcrypto, and the
# key file it is keyed from (docs/control.md). A library of its own, so only what signs
# or checks commands links libcrypto.
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
add_library(kata_hal_crypto
  hmac_sha256.cpp
  control_key.cpp
)
add_library(kata::hal_crypto ALIAS kata_hal_crypto)
target_include_directories(kata_hal_crypto PUBLIC $<BUILD_INTERFACE:${KATA_SOURCE_ROOT}>)
target_link_libraries(kata_hal_crypto PUBLIC kata::engine OpenSSL::Crypto PRIVATE kata_warnings)
