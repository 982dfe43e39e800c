# What `cmake --install` puts under the prefix, and the .deb CPack builds:
#   bin/                       every program
#   share/airdrop/qos/         the Fast DDS QoS profiles the programs load by
#                              default (found next to the executable:
#                              <bin>/../share/airdrop/qos, participant.h)
#   share/airdrop/idl/         the wire types, for other DDS tools
#                              (Cyclone DDS, fastddsgen, rtiddsgen)
#   share/airdrop/proto/       the configuration schema (--config files)
#   share/doc/airdrop/         README, CHANGELOG
# The package is built portable: `cpack` refuses a build configured with
# AIRDROP_NATIVE=ON, whose programs would need the build machine's CPU
# (deploy/package.sh configures one with AIRDROP_NATIVE=OFF).
include(GNUInstallDirs)

set(_airdrop_programs airdrop-train airdrop-eval)
if(AIRDROP_WITH_DDS)
  list(APPEND _airdrop_programs airdrop-actor airdrop-replay airdrop-learner airdrop-spy)
  install(FILES ${PROJECT_SOURCE_DIR}/deploy/qos/airdrop_qos.xml
          DESTINATION ${CMAKE_INSTALL_DATADIR}/airdrop/qos COMPONENT airdrop)
  install(FILES ${PROJECT_SOURCE_DIR}/idl/airdrop.idl
          DESTINATION ${CMAKE_INSTALL_DATADIR}/airdrop/idl COMPONENT airdrop)
endif()
install(TARGETS ${_airdrop_programs} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT airdrop)
install(FILES ${PROJECT_SOURCE_DIR}/common/proto/config.proto
        DESTINATION ${CMAKE_INSTALL_DATADIR}/airdrop/proto COMPONENT airdrop)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/CHANGELOG.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT airdrop)

set(CPACK_PACKAGE_NAME airdrop)
set(CPACK_PACKAGE_VENDOR "airdrop developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Distributed PER-DDPG training of UAV airdrop manoeuvres over Fast DDS")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "airdrop developers <airdrop@localhost>")
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# Runtime library dependencies from the binaries (dpkg-shlibdeps).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_STRIP_FILES ON)
set(CPACK_INSTALL_CMAKE_PROJECTS "${PROJECT_BINARY_DIR};${PROJECT_NAME};airdrop;/")
set(AIRDROP_PACKAGE_NATIVE ${AIRDROP_NATIVE})
set(CPACK_PROJECT_CONFIG_FILE ${PROJECT_BINARY_DIR}/CPackProjectConfig.cmake)
file(WRITE ${PROJECT_BINARY_DIR}/CPackProjectConfig.cmake
     "if(\"${AIRDROP_NATIVE}\")\n"
     "  message(FATAL_ERROR \"airdrop: this build uses -march=native (AIRDROP_NATIVE=ON); its "
     "programs need this machine's CPU. Package a portable build: deploy/package.sh\")\n"
     "endif()\n")
include(CPack)
