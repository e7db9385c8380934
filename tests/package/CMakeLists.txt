# kata as a library, as a consumer sees it: install this build tree into a temporary
# prefix, build tests/package/consumer against that prefix alone (find_package(kata)),
# run it. Part of the default run (label package).
#
# Under a sanitizer the installed static library holds sanitized code, so the consumer
# is compiled and linked with the same -fsanitize flags; a cross build passes its
# toolchain file and runs the consumer under the emulator.
if(KATA_SANITIZE)
  string(REPLACE ";" "," _sanitizers "${KATA_SANITIZE}")
  set(_consumer_flags "-fsanitize=${_sanitizers} -fno-omit-frame-pointer -fno-sanitize-recover=all")
else()
  set(_consumer_flags "")
endif()
list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " _emulator)
find_program(KATA_PKG_CONFIG NAMES pkg-config pkgconf)
add_test(NAME package_install_and_consume
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${CMAKE_BINARY_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_test
                 -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DGENERATOR=${CMAKE_GENERATOR}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                 -DTOOLCHAIN_FILE=${CMAKE_TOOLCHAIN_FILE}
                 "-DEMULATOR=${_emulator}"
                 "-DCONSUMER_FLAGS=${_consumer_flags}"
                 "-DPKG_CONFIG=${KATA_PKG_CONFIG}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.cmake)
set_tests_properties(package_install_and_consume PROPERTIES LABELS package TIMEOUT 180)
