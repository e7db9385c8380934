# The documents a newcomer reads, checked as the code is:
#  - ReadmeTour: the README's five-minute tour, run as it stands, against the kata
#    built here and the shared recordings (label realdata: it needs them).
#  - DocsConventions: README under 200 lines, no tracker numbers anywhere in the tree
#    (tests/docs/conventions.sh).
add_test(NAME ReadmeTour
         COMMAND ${CMAKE_COMMAND} -E env KATA=$<TARGET_FILE:kata> KATA_MOCAP_DIR_DEFAULT=${KATA_MOCAP_DIR}
                 KATA_TOUR_OUT=${CMAKE_CURRENT_BINARY_DIR}/tour
                 ${CMAKE_CURRENT_SOURCE_DIR}/readme_tour.sh ${KATA_SOURCE_ROOT}/README.md)
set_tests_properties(ReadmeTour PROPERTIES LABELS "realdata;cli" TIMEOUT 300 RUN_SERIAL TRUE)
add_test(NAME DocsConventions COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/conventions.sh ${KATA_SOURCE_ROOT})
set_tests_properties(DocsConventions PROPERTIES LABELS unit TIMEOUT 60)

# Every C++ source as .clang-format says (tools/format.sh rewrites them). Needs
# clang-format 14 (tools/setup-debian.sh installs it): another version formats
# differently, so the check is refused, naming the version, rather than run with it.
add_test(NAME format COMMAND ${KATA_SOURCE_ROOT}/tools/format.sh --check)
set_tests_properties(format PROPERTIES LABELS unit TIMEOUT 120)
