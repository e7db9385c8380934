# kata as an unattended service (docs/service.md): the systemd unit, the service user
# (sysusers.d), the udev rule for its devices and the example configuration, installed
# with the binary (component runtime), and the .deb CPack builds from them.
#
# Destinations are relative to the install prefix, except the configuration: under
# prefix /usr (the .deb) it goes to /etc/kata, as GNUInstallDirs places sysconfdir,
# otherwise to <prefix>/etc/kata. Both are decided when installing, so
# `cmake --install --prefix DIR` never writes outside DIR (DESTDIR is honoured).
include(GNUInstallDirs)

install(CODE [[
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(KATA_SYSCONF_DIR "/etc/kata")
  else()
    set(KATA_SYSCONF_DIR "${CMAKE_INSTALL_PREFIX}/etc/kata")
  endif()
]] COMPONENT runtime)
# The unit names the installed binary and the configuration by absolute path: written
# when installing, for the prefix installed to, into a folder of that prefix's own (two
# installs at once, e.g. CPack's and tests/package's, must not share one file).
install(CODE "
  set(KATA_INSTALL_FULL_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
  set(KATA_INSTALL_CONFIG \"\${KATA_SYSCONF_DIR}/kata.toml\")
  string(MD5 _kata_install_id \"\$ENV{DESTDIR}|\${CMAKE_INSTALL_PREFIX}\")
  set(_kata_unit \"${CMAKE_CURRENT_BINARY_DIR}/unit-\${_kata_install_id}/kata.service\")
  configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/kata.service\" \"\${_kata_unit}\" @ONLY)
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\" TYPE FILE FILES \"\${_kata_unit}\")
" COMPONENT runtime)
install(FILES kata.sysusers RENAME kata.conf DESTINATION lib/sysusers.d COMPONENT runtime)
install(FILES 60-kata.rules DESTINATION lib/udev/rules.d COMPONENT runtime)
# file(INSTALL) itself: install(FILES) would put the prefix in front of /etc. It adds
# DESTDIR to the absolute destination as install(FILES) does.
install(CODE "file(INSTALL DESTINATION \"\${KATA_SYSCONF_DIR}\" TYPE FILE FILES \"${CMAKE_CURRENT_SOURCE_DIR}/kata.toml\")"
        COMPONENT runtime)
install(FILES ${KATA_SOURCE_ROOT}/docs/service.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
# The licence (Apache-2.0, LICENSE at the top of the tree) in Debian's machine-readable
# form, where Debian policy wants it: /usr/share/doc/kata/copyright.
install(FILES copyright DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)

# ---- What Debian policy wants beside the files (lintian: 0 errors, 0 warnings, checked
# by tests/service when lintian is installed): a changelog and a manual page, each
# compressed with gzip -9n; the maintainer is the publisher's.
set(KATA_PACKAGE_MAINTAINER "kata maintainers <kata@example.org>"
    CACHE STRING "The .deb's Maintainer field, 'Name <mail>': whoever publishes the package sets their own")
# The changelog's date: SOURCE_DATE_EPOCH when set (reproducible builds), else now.
string(TIMESTAMP KATA_CHANGELOG_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)
configure_file(debian/changelog.in "${CMAKE_CURRENT_BINARY_DIR}/changelog" @ONLY)
find_program(KATA_GZIP gzip REQUIRED)
add_custom_command(OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/changelog.gz"
                   COMMAND ${KATA_GZIP} -9nkf "${CMAKE_CURRENT_BINARY_DIR}/changelog"
                   DEPENDS "${CMAKE_CURRENT_BINARY_DIR}/changelog" VERBATIM)
set(_kata_package_docs "${CMAKE_CURRENT_BINARY_DIR}/changelog.gz")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/changelog.gz" DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
# The manual page: kata --help as help2man formats it (Debian help2man); without it, none.
find_program(KATA_HELP2MAN help2man)
if(KATA_HELP2MAN)
  add_custom_command(OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/kata.1.gz"
                     COMMAND ${KATA_HELP2MAN} --no-info --name "real-time motion engine: shows an expert's version of a move"
                             --version-string ${PROJECT_VERSION} --output "${CMAKE_CURRENT_BINARY_DIR}/kata.1" $<TARGET_FILE:kata>
                     COMMAND ${KATA_GZIP} -9nf "${CMAKE_CURRENT_BINARY_DIR}/kata.1"
                     DEPENDS kata VERBATIM)
  list(APPEND _kata_package_docs "${CMAKE_CURRENT_BINARY_DIR}/kata.1.gz")
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/kata.1.gz" DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime)
else()
  message(STATUS "tools/service: help2man not found: the .deb has no manual page (lintian: no-manual-page)")
endif()
add_custom_target(kata_package_docs ALL DEPENDS ${_kata_package_docs})

# ---- The .deb: `cpack -G DEB` in the build tree (or `cmake --build . --target package`).
# One package, kata, holding the runtime component; the library (component development)
# is not in it. Run-time dependencies come from dpkg-shlibdeps over the binary.
set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "kata")
set(CPACK_PACKAGE_VENDOR "kata")
set(CPACK_PACKAGE_CONTACT "${KATA_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
# The extended description (lintian: extended-description-is-empty), after the synopsis.
# CPack puts the summary first as the synopsis; lines under 80 characters.
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION
    "kata recognises a move a person makes in front of a motion-capture system,
estimates how far through it they are from a few of their markers, and shows
an expert actor's version of that move at exactly that point, 30 times a
second, whatever the person's body size. It reads OptiTrack NatNet, KMRK
datagrams, a ReActor over USB or a recording, and sends pose indices over UDP,
serial, OSC or a WebSocket to a display. It runs as a systemd service for
unattended kiosks.")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
# With CPACK_SET_DESTDIR, CPack installs with CMAKE_INSTALL_PREFIX = CPACK_INSTALL_PREFIX.
set(CPACK_INSTALL_PREFIX "/usr")
# The configuration goes to /etc (an absolute destination): install under DESTDIR.
set(CPACK_SET_DESTDIR ON)
# Stripped, as Debian ships binaries (the debug information would be an -dbgsym package).
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME "kata")
set(CPACK_DEBIAN_FILE_NAME "DEB-DEFAULT")
set(CPACK_DEBIAN_PACKAGE_SECTION "misc")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
# postinst creates the user with systemd-sysusers when present, adduser otherwise.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "adduser")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "systemd, udev")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA
    "${CMAKE_CURRENT_SOURCE_DIR}/debian/conffiles;${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst;${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm;${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
