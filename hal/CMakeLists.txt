# Device adapters, one library per device family, each implementing engine ports
# (engine/ports). Each subfolder that exists is built; see docs/architecture.md.
foreach(_adapter sim net serial reactor gpio replay crypto natnet osc web)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_adapter}/CMakeLists.txt")
    add_subdirectory(${_adapter})
  endif()
endforeach()
