# OptiTrack NatNet (docs/sources.md): the packet codec alone, so that the fuzz target and
# a test server can use it without sockets.
add_library(kata_hal_natnet_codec natnet_codec.cpp)
add_library(kata::hal_natnet_codec ALIAS kata_hal_natnet_codec)
target_link_libraries(kata_hal_natnet_codec PUBLIC kata::runtime PRIVATE kata_warnings)

# The client: NatNetSource, a MocapSource over the command and data sockets.
add_library(kata_hal_natnet natnet_source.cpp)
add_library(kata::hal_natnet ALIAS kata_hal_natnet)
target_link_libraries(kata_hal_natnet PUBLIC kata_hal_natnet_codec kata::hal_net PRIVATE kata_warnings)
