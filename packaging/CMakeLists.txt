# Installing reconf (docs/packaging.md). Three install components:
#   dev      the static libraries, their headers, the exported CMake targets
#            (reconf::reconf, reconf::lcm) and the pkg-config files
#   runtime  the applications, the message definitions (.lcm), the example
#            scenarios and the docs
#   service  the systemd unit and /etc/reconf/reconfd.ini: system paths, so
#            only with `cmake --install build --component service` or in the
#            .deb, never in a plain `cmake --install` to a prefix
# and CPack's Debian packages: reconf (runtime + service) and libreconf-dev
# (dev), built by `cpack -G DEB` in the build directory.
include(CMakePackageConfigHelpers)
set(RECONF_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/reconf)
set(RECONF_DATA_DIR ${CMAKE_INSTALL_DATADIR}/reconf)

# --- dev: libraries, headers, CMake package, pkg-config ---
install(TARGETS reconf EXPORT reconfTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        COMPONENT dev)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/include/reconf ${PROJECT_BINARY_DIR}/lib/include/reconf
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev FILES_MATCHING PATTERN "*.h")
install(EXPORT reconfTargets NAMESPACE reconf:: DESTINATION ${RECONF_CMAKE_DIR} COMPONENT dev)
if(RECONF_WITH_LCM)
  install(TARGETS reconf_lcm reconf_lcmtypes EXPORT reconfLcmTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/lcm/include/reconf
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev FILES_MATCHING PATTERN "*.h")
  install(FILES ${RECONF_LCM_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/reconf/lcmtypes
          COMPONENT dev)
  install(EXPORT reconfLcmTargets NAMESPACE reconf:: DESTINATION ${RECONF_CMAKE_DIR}
          COMPONENT dev)
  install(FILES ${PROJECT_SOURCE_DIR}/cmake/FindLCM.cmake DESTINATION ${RECONF_CMAKE_DIR}
          COMPONENT dev)
  install(FILES ${RECONF_LCM_FILES} DESTINATION ${RECONF_DATA_DIR}/lcmtypes COMPONENT runtime)
endif()
configure_package_config_file(reconfConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/reconfConfig.cmake
                              INSTALL_DESTINATION ${RECONF_CMAKE_DIR})
# 0.x: a minor release may change the API, so only the same minor matches.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/reconfConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/reconfConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/reconfConfigVersion.cmake
        DESTINATION ${RECONF_CMAKE_DIR} COMPONENT dev)

# pkg-config files, relocatable (prefix from ${pcfiledir}); the directories
# of SUNDIALS and LCM are those this build found, left out when the compiler
# searches them anyway.
set(RECONF_PC_DIR ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
string(REGEX REPLACE "[^/]+" ".." RECONF_PC_PREFIX "${RECONF_PC_DIR}") # lib/pkgconfig: ../..
set(sundials_dir $<TARGET_LINKER_FILE_DIR:SUNDIALS::cvode_shared>)
set(RECONF_PC_SUNDIALS_L
    "$<$<NOT:$<IN_LIST:${sundials_dir},${CMAKE_C_IMPLICIT_LINK_DIRECTORIES}>>:-L${sundials_dir} >")
set(pc_files reconf)
if(RECONF_WITH_LCM)
  get_filename_component(lcm_dir ${LCM_LIBRARY} DIRECTORY)
  set(RECONF_PC_LCM_L "")
  if(NOT lcm_dir IN_LIST CMAKE_C_IMPLICIT_LINK_DIRECTORIES)
    set(RECONF_PC_LCM_L "-L${lcm_dir} ")
  endif()
  set(RECONF_PC_LCM_I "")
  if(NOT LCM_INCLUDE_DIR IN_LIST CMAKE_C_IMPLICIT_INCLUDE_DIRECTORIES)
    set(RECONF_PC_LCM_I " -I${LCM_INCLUDE_DIR}")
  endif()
  list(APPEND pc_files reconf-lcm)
endif()
foreach(pc ${pc_files})
  configure_file(${pc}.pc.in ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc.genex @ONLY)
  file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc
       INPUT ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc.genex)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc DESTINATION ${RECONF_PC_DIR} COMPONENT dev)
endforeach()

# --- runtime: applications, scenarios, docs ---
# reconf-flood (hostile packets for the tests) is not installed.
if(RECONF_BUILD_APPS)
  set(apps reconf-sim reconf-bench reconf-reference reconf-kind)
  if(RECONF_WITH_LCM)
    list(APPEND apps reconfd reconf-decisions)
  endif()
  install(TARGETS ${apps} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endif()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION ${RECONF_DATA_DIR}/scenarios
        COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}
        COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}
        COMPONENT runtime)

# --- service: the systemd unit and the default config (system paths) ---
# The unit of tools/deploy names /usr/local; the installed one names the
# prefix it is installed under, known only at install time (cpack: /usr).
set(RECONF_SYSTEMD_UNIT_DIR /lib/systemd/system CACHE PATH
    "Where the service component installs reconfd.service (Debian 12: /lib/systemd/system)")
if(RECONF_WITH_LCM AND RECONF_BUILD_APPS)
  set(unit_in ${PROJECT_SOURCE_DIR}/tools/deploy/reconfd.service)
  set(unit_out ${CMAKE_CURRENT_BINARY_DIR}/service/reconfd.service)
  install(CODE "
    file(READ \"${unit_in}\" unit)
    string(REPLACE \"/usr/local/bin/\" \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/\" unit \"\${unit}\")
    string(REPLACE \"/usr/local/share/doc/reconf/\" \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}/\" unit \"\${unit}\")
    file(WRITE \"${unit_out}\" \"\${unit}\")
    file(INSTALL DESTINATION \"${RECONF_SYSTEMD_UNIT_DIR}\" TYPE FILE PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ FILES \"${unit_out}\")"
    COMPONENT service EXCLUDE_FROM_ALL)
  install(FILES ${PROJECT_SOURCE_DIR}/tools/deploy/reconfd.ini DESTINATION /etc/reconf
          COMPONENT service EXCLUDE_FROM_ALL)
endif()

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR) # not when reconf is a subproject
  include(${CMAKE_CURRENT_SOURCE_DIR}/debian.cmake)
endif()
