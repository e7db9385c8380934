# Every parser has a fuzz target: fuzz_<parser>.cpp defines LLVMFuzzerTestOneInput.
#  - Always built as fuzz_<parser>_replay: runs the target over its seed corpus and
#    deterministic mutations of it (truncations, byte flips) in ctest, with any
#    compiler, and over grown/<parser> (the long runs' minimised corpus) once each.
#    Label: fuzz-smoke (part of the README's test command).
#  - With -DKATA_FUZZ=ON and clang (preset `fuzz`): fuzz_<parser>, a libFuzzer binary
#    for long runs (tools/fuzz.sh; see docs/fuzzing.md). Not part of the test command.
set(KATA_FUZZ_TARGETS c3d asf amc bvh trc tables truth)
# The ReActor packet decoder (hal/reactor), built only when its folder is.
if(TARGET kata_hal_reactor_codec)
  list(APPEND KATA_FUZZ_TARGETS reactor)
endif()
# The NatNet decoder (hal/natnet): seeds generated here (corpus/natnet), and a second
# replay over the real Motive packets of ../shared/data/natnet (label realdata too).
if(TARGET kata_hal_natnet_codec)
  list(APPEND KATA_FUZZ_TARGETS natnet)
  set(KATA_FUZZ_LIBRARIES_natnet kata_hal_natnet_codec)
endif()
# The wire formats of the pose link and the marker datagram, and the serial framing.
list(APPEND KATA_FUZZ_TARGETS pose_packet marker_datagram cobs_stream)
# The control datagram, checked with the real HMAC-SHA256 (platform/linux, libcrypto).
list(APPEND KATA_FUZZ_TARGETS control_datagram)
# The move-event packet and the pose stream decoder fed both kinds.
list(APPEND KATA_FUZZ_TARGETS move_event)
# kata display's intake and pictures (tools/display), against the frame step tests' tables.
if(TARGET kata_display)
  list(APPEND KATA_FUZZ_TARGETS display_intake)
endif()
# Libraries a target needs beyond the engine: fuzz_tables reseals its inputs' CRC.
set(KATA_FUZZ_LIBRARIES_tables ZLIB::ZLIB)
set(KATA_FUZZ_LIBRARIES_reactor kata_hal_reactor_codec)
# fuzz_truth: the parser of `kata eval --truth` lives in the tool's library.
set(KATA_FUZZ_LIBRARIES_truth kata_eval)
set(KATA_FUZZ_LIBRARIES_control_datagram kata::hal_crypto)
# fuzz_config: kata run's TOML configuration, applied to CLI11 options (tools/run).
list(APPEND KATA_FUZZ_TARGETS config)
set(KATA_FUZZ_LIBRARIES_config kata_config)
set(KATA_FUZZ_LIBRARIES_display_intake kata_display)
# fuzz_plan: kata train's plan (tools/train/plan), the marker grouping included.
list(APPEND KATA_FUZZ_TARGETS plan)
set(KATA_FUZZ_LIBRARIES_plan kata_plan)

# The list tools/fuzz.sh runs by default: every target, named in one place (here).
string(REPLACE ";" "\n" _kata_fuzz_target_lines "${KATA_FUZZ_TARGETS}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/fuzz_targets.txt "${_kata_fuzz_target_lines}\n")

foreach(target IN LISTS KATA_FUZZ_TARGETS)
  add_executable(fuzz_${target}_replay fuzz_${target}.cpp replay_main.cpp)
  target_link_libraries(fuzz_${target}_replay PRIVATE kata::engine ${KATA_FUZZ_LIBRARIES_${target}} kata_warnings)
  # The minimised corpus of the long runs (tools/fuzz.sh --merge), where there is one:
  # each input once, beside the seeds and their mutations.
  set(_grown "")
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/grown/${target})
    set(_grown ${CMAKE_CURRENT_SOURCE_DIR}/grown/${target})
  endif()
  add_test(NAME fuzz_${target}_replay
           COMMAND fuzz_${target}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target} ${_grown})
  set_tests_properties(fuzz_${target}_replay PROPERTIES LABELS fuzz-smoke TIMEOUT 300)

  if(KATA_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
      message(FATAL_ERROR "KATA_FUZZ needs clang (libFuzzer): use the `fuzz` preset")
    endif()
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE kata::engine ${KATA_FUZZ_LIBRARIES_${target}} kata_warnings)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

if(TARGET fuzz_natnet_replay)
  get_filename_component(_natnet_dir "${KATA_MOCAP_DIR}/../natnet" ABSOLUTE)
  add_test(NAME fuzz_natnet_real_packets_replay COMMAND fuzz_natnet_replay ${_natnet_dir})
  set_tests_properties(fuzz_natnet_real_packets_replay PROPERTIES LABELS "fuzz-smoke;realdata" TIMEOUT 300)
endif()
