# UDP adapters: the pose sink (one packet per datagram), the KMRK marker source, the
# control port (signed control datagrams, docs/control.md) and the status lines of
# kata run (--status udp:).
add_library(kata_hal_net
  endpoint.cpp
  udp_pose_sink.cpp
  udp_marker_source.cpp
  udp_control_receiver.cpp
  udp_status_sender.cpp
)
add_library(kata::hal_net ALIAS kata_hal_net)
target_link_libraries(kata_hal_net PUBLIC kata::engine PRIVATE kata_warnings)
