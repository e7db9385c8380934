# The operating system: clock, deadlines, threads, real-time setup (platform/linux).
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/linux/CMakeLists.txt")
  add_subdirectory(linux)
endif()
