# The .deb built from this build tree, installed, verified and purged (needs root; skips
# saying so otherwise). In the default run: about 25 s here (Debug build, the binary
# stripped to 5 MB), most of it CPack's install, dpkg-shlibdeps and dpkg -i.
add_executable(deb_package_tests deb_package_test.cpp)
target_link_libraries(deb_package_tests PRIVATE GTest::gtest_main kata_warnings)
target_include_directories(deb_package_tests PRIVATE ${KATA_SOURCE_ROOT})
target_compile_definitions(deb_package_tests PRIVATE KATA_BUILD_DIR="${CMAKE_BINARY_DIR}" KATA_CPACK="${CMAKE_CPACK_COMMAND}"
                                                     KATA_PACKAGE_MAINTAINER="${KATA_PACKAGE_MAINTAINER}"
                                                     KATA_WITH_WEB=$<BOOL:$<TARGET_EXISTS:kata_web_display>>)
add_dependencies(deb_package_tests kata)
# dpkg's lock: one package test at a time.
kata_discover_tests(deb_package_tests LABELS package root TIMEOUT 300 RESOURCE_LOCK dpkg)
