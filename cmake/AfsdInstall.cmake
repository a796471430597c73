# install() rules (docs/install.md): `cmake --install` and the Debian package (debian/) lay out the same
# tree. With CMAKE_INSTALL_PREFIX=/usr (the package) GNUInstallDirs puts the config in /etc; systemd's
# directories follow Debian 12 (/lib/systemd/system for units). Under any other prefix everything stays
# below it (<prefix>/lib/systemd/system and friends, which systemd and systemd-sysusers also read
# for /usr/local).
include(GNUInstallDirs)

if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(AFSD_SYSTEMD_UNIT_DIR "/lib/systemd/system")
  set(AFSD_SYSTEMD_NETWORK_DIR "/lib/systemd/network")
else()
  set(AFSD_SYSTEMD_UNIT_DIR "${CMAKE_INSTALL_PREFIX}/lib/systemd/system")
  set(AFSD_SYSTEMD_NETWORK_DIR "${CMAKE_INSTALL_PREFIX}/lib/systemd/network")
endif()
set(AFSD_SYSUSERS_DIR "${CMAKE_INSTALL_PREFIX}/lib/sysusers.d")
set(AFSD_TMPFILES_DIR "${CMAKE_INSTALL_PREFIX}/lib/tmpfiles.d")
set(AFSD_DOC_DIR "${CMAKE_INSTALL_DATAROOTDIR}/doc/afsd-feeder")
set(AFSD_FULL_DOC_DIR "${CMAKE_INSTALL_FULL_DATAROOTDIR}/doc/afsd-feeder")

install(TARGETS afsd-feederd afsd-model afsd-monitor afsd-cmd afsd-dem afsd-sim-drive afsd-plot afsd-web
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The shipped config, its Fast DDS profile and the powders (conffiles in the package).
install(FILES config/afsd-feeder.yaml config/fastdds-profile.xml DESTINATION ${AFSD_INSTALLED_CONFIG_DIR})
install(DIRECTORY config/powders DESTINATION ${AFSD_INSTALLED_CONFIG_DIR} FILES_MATCHING PATTERN "*.yaml")

# The unit names the installed daemon and config.
configure_file(config/afsd-feederd.service.in ${CMAKE_BINARY_DIR}/afsd-feederd.service @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/afsd-feederd.service DESTINATION ${AFSD_SYSTEMD_UNIT_DIR})
# can0 for systemd-networkd: its bit rate (can.bitrate_kbit_s) and the kernel's bus-off restart.
install(FILES config/80-afsd-can0.network DESTINATION ${AFSD_SYSTEMD_NETWORK_DIR})
install(FILES config/afsd-feeder.sysusers.conf DESTINATION ${AFSD_SYSUSERS_DIR} RENAME afsd-feeder.conf)
install(FILES config/afsd-feeder.tmpfiles.conf DESTINATION ${AFSD_TMPFILES_DIR} RENAME afsd-feeder.conf)

install(FILES README.md DESTINATION ${AFSD_DOC_DIR})
install(DIRECTORY docs/ DESTINATION ${AFSD_DOC_DIR}/docs)
install(FILES config/security/README.md config/security/governance.xml config/security/permissions.xml
        DESTINATION ${AFSD_DOC_DIR}/security)
# Beside security/, where make-dev-pki.sh looks for it (../fastdds-profile-secure.xml.in).
install(FILES config/fastdds-profile-secure.xml.in DESTINATION ${AFSD_DOC_DIR})
install(PROGRAMS config/security/make-dev-pki.sh DESTINATION ${AFSD_DOC_DIR}/security)
# The ROS 2 interface package generated from idl/ (idl/CMakeLists.txt), to copy into a ROS 2 workspace.
install(DIRECTORY ${CMAKE_BINARY_DIR}/ros2/afsd DESTINATION ${AFSD_DOC_DIR}/ros2)
