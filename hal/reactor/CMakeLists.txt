# The ReActor driver (docs/reactor.md), in two libraries so that the packet format can
# be used without libusb (fuzz target, tests, a simulator that plays a device):
#  - kata_hal_reactor_codec: the documented packet format, encoder and decoder
#    (engine types + zlib's CRC-32 only).
#  - kata_hal_reactor: the libusb transport and the MocapSource built on both.
add_library(kata_hal_reactor_codec reactor_codec.cpp)
add_library(kata::hal_reactor_codec ALIAS kata_hal_reactor_codec)
target_link_libraries(kata_hal_reactor_codec PUBLIC kata::engine PRIVATE ZLIB::ZLIB kata_warnings)

pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
add_library(kata_hal_reactor usb_transport.cpp reactor_source.cpp)
add_library(kata::hal_reactor ALIAS kata_hal_reactor)
target_link_libraries(kata_hal_reactor PUBLIC kata_hal_reactor_codec PRIVATE PkgConfig::LIBUSB kata_warnings)
