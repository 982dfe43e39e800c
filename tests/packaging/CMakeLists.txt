# Packaging: the install rules (cmake/Install.cmake) and the portable .deb.
if(AIRDROP_WITH_DDS)
  add_test(NAME package.InstalledProgramsRunFromThePrefix
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh install ${PROJECT_BINARY_DIR})
  set_tests_properties(package.InstalledProgramsRunFromThePrefix PROPERTIES LABELS integration
                       TIMEOUT 300)
  # Builds build/package (a portable Release build of the programs) first:
  # minutes on a fresh clone.
  add_test(NAME package.PortableDebRunsFromATemporaryRoot
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh deb ${PROJECT_SOURCE_DIR})
  set_tests_properties(package.PortableDebRunsFromATemporaryRoot PROPERTIES LABELS package
                       TIMEOUT 1800)
endif()
