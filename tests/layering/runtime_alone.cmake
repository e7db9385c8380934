# The run-time core stands alone (engine/CMakeLists.txt, engine/README.md): kata_runtime
# includes nothing of kata_offline or kata_kiosk, and its archive needs no symbol from
# them. Run by ctest (label unit):
#   cmake -DSOURCE_ROOT=... -DRUNTIME_SOURCES="a.cpp;b.cpp" -DRUNTIME_LIBRARY=libkata_runtime.a -DNM=nm -P runtime_alone.cmake
# 1. Includes: every quoted "engine/..." include reachable from the runtime's sources
#    stays inside the runtime's folders.
# 2. Symbols (by name, before any argument list): no kata:: symbol that the archive
#    uses is left undefined by it, and none
#    of the offline families (readers, segmentation, regression, alignment, training,
#    the file writers) is defined in it.
# 3. No file is written by it: the archive calls none of open, write, fsync, rename.
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/../../cmake/include_closure.cmake)
set(offline_paths "engine/method/" "engine/synth/" "engine/kinematics/" "engine/kiosk/" "engine/io/c3d" "engine/io/asf_amc"
                  "engine/io/bvh" "engine/io/trc" "engine/io/csv" "engine/io/text_cursor" "engine/io/read_recording"
                  "engine/core/recording" "engine/core/resample" "engine/io/atomic_file" "engine/tables/tables_writer")
kata_include_closure("${SOURCE_ROOT}" FILES ${RUNTIME_SOURCES} OUT seen)
set(problems "")
foreach(file IN LISTS seen)
  file(STRINGS "${SOURCE_ROOT}/${file}" includes REGEX "^#include \"engine/")
  foreach(line IN LISTS includes)
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" header "${line}")
    foreach(prefix IN LISTS offline_paths)
      string(FIND "${header}" "${prefix}" at)
      if(at EQUAL 0)
        list(APPEND problems "${file} includes ${header} (offline)")
      endif()
    endforeach()
  endforeach()
endforeach()

execute_process(COMMAND ${NM} -C -u ${RUNTIME_LIBRARY} OUTPUT_VARIABLE undefined_text RESULT_VARIABLE nm_failed)
execute_process(COMMAND ${NM} -C --defined-only ${RUNTIME_LIBRARY} OUTPUT_VARIABLE defined_text)
if(nm_failed)
  message(FATAL_ERROR "runtime_alone: ${NM} failed on ${RUNTIME_LIBRARY}")
endif()
string(REPLACE "\n" ";" undefined_lines "${undefined_text}")
string(REPLACE "\n" ";" defined_lines "${defined_text}")
set(defined "")
foreach(line IN LISTS defined_lines)
  if("${line}" MATCHES "^[0-9a-f]+ [A-Za-z] (kata::[^(<]*)")
    set(symbol "${CMAKE_MATCH_1}")
    list(APPEND defined "${symbol}")
    if("${symbol}" MATCHES "^kata::(read_c3d|read_asf|read_amc|read_bvh|read_trc|read_recording|segment|align_dtw|align_sync|train|train_motions|select_stepwise|Recording::|write_tables|write_file_atomically)")
      list(APPEND problems "defines ${symbol} (offline)")
    endif()
  endif()
endforeach()
foreach(line IN LISTS undefined_lines)
  if("${line}" MATCHES "^ *U (kata::[^(<]*)")
    set(symbol "${CMAKE_MATCH_1}")
    if(NOT symbol IN_LIST defined)
      list(APPEND problems "needs ${symbol}, which it does not define")
    endif()
  endif()
endforeach()
foreach(line IN LISTS undefined_lines)
  if("${line}" MATCHES "^ *U (open|open64|write|fsync|rename|unlink)$")
    list(APPEND problems "calls ${CMAKE_MATCH_1} (a file writer)")
  endif()
endforeach()
list(LENGTH seen files)
if(problems)
  list(JOIN problems "\n  " text)
  message(FATAL_ERROR "kata_runtime does not stand alone:\n  ${text}")
endif()
message(STATUS "kata_runtime stands alone: ${files} files reached from its sources, no offline include or symbol")
