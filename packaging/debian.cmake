# CPack: `cpack -G DEB` in the build directory makes two Debian packages
# (docs/packaging.md, "The Debian packages"):
#   reconf         reconfd, reconf-sim, reconf-bench, reconf-reference,
#                  reconf-decisions, the systemd unit (enabled by nothing),
#                  /etc/reconf/reconfd.ini (a conffile), scenarios, message
#                  definitions and docs;
#                  Depends from dpkg-shlibdeps (liblcm1, libsundials-*, libinih1)
#   libreconf-dev  the static libraries, headers, CMake package and
#                  pkg-config files; Depends on the -dev packages they link
# Split because the vehicle computer needs only the first, and libsundials-dev
# (which the second needs) pulls in MPI and PETSc.
set(RECONF_PACKAGE_CONTACT "reconf maintainers <reconf-maintainers@example.org>" CACHE STRING
    "Maintainer field of the Debian packages (set it when publishing them)")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME reconf)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "${RECONF_PACKAGE_CONTACT}")
set(CPACK_PACKAGE_VENDOR "reconf")
# CPack's default summary, so that CPackDeb does not put one synopsis on top
# of both packages' descriptions, whose first lines are their own synopses.
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${CMAKE_PROJECT_NAME} built using CMake")
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_BINARY_DIR}/packages)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_SET_DESTDIR OFF)
set(CPACK_STRIP_FILES ON)

# What Debian wants in every package's doc directory: the copyright file and
# a changelog.Debian.gz (one entry, dated by SOURCE_DATE_EPOCH when set), in
# components of their own that only the packages install.
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
string(TIMESTAMP RECONF_CHANGELOG_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)
foreach(pkg reconf libreconf-dev)
  set(PKG ${pkg})
  string(REPLACE "-" "_" component deb_${pkg})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/debian/${pkg})
  configure_file(debian/changelog.in ${out}/changelog.Debian @ONLY)
  execute_process(COMMAND gzip -9nc INPUT_FILE ${out}/changelog.Debian
                  OUTPUT_FILE ${out}/changelog.Debian.gz RESULT_VARIABLE gzip_status)
  if(NOT gzip_status EQUAL 0)
    message(FATAL_ERROR "gzip failed on ${out}/changelog.Debian")
  endif()
  install(FILES debian/copyright ${out}/changelog.Debian.gz
          DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${pkg} COMPONENT ${component} EXCLUDE_FROM_ALL)
endforeach()

set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime service deb_reconf dev deb_libreconf_dev)
set(CPACK_COMPONENT_RUNTIME_GROUP reconf)
set(CPACK_COMPONENT_SERVICE_GROUP reconf)
set(CPACK_COMPONENT_DEB_RECONF_GROUP reconf)
set(CPACK_COMPONENT_DEV_GROUP dev)
set(CPACK_COMPONENT_DEB_LIBRECONF_DEV_GROUP dev)
set(CPACK_COMPONENTS_GROUPING ONE_PER_GROUP)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT) # NAME_VERSION-RELEASE_ARCH.deb
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)

set(CPACK_DEBIAN_RECONF_PACKAGE_NAME reconf)
set(CPACK_DEBIAN_RECONF_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RECONF_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RECONF_DESCRIPTION "predictive reconfiguration of redundant vehicle units (MCTSUP)
reconf chooses, step by step, which redundant units of a vehicle run, so that
degradation is delayed until the mission is done. This package holds reconfd
(the LCM daemon for the vehicle computer, with its systemd unit, enabled by
nothing), reconf-sim (the closed-loop simulator), reconf-bench,
reconf-reference, reconf-decisions (decisions of an LCM log), example
scenarios, the LCM message definitions and the docs.")
set(debian_dir ${CMAKE_CURRENT_SOURCE_DIR}/debian)
set(CPACK_DEBIAN_RECONF_PACKAGE_CONTROL_EXTRA
    ${debian_dir}/conffiles ${debian_dir}/postinst ${debian_dir}/prerm ${debian_dir}/postrm)

set(CPACK_DEBIAN_DEV_PACKAGE_NAME libreconf-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "libsundials-dev (>= 6), libinih-dev, liblcm-dev")
set(CPACK_DEBIAN_DEV_DESCRIPTION "predictive reconfiguration by MCTSUP - static libraries and headers
The reconf planner as static C11 libraries: reconf (the core: systems,
models, particle sets, the MCTSUP planner; it links no transport) and
reconf_lcm (the LCM adapter with reconfd's message types), with headers, a
CMake package (find_package(reconf): reconf::reconf, reconf::lcm) and
pkg-config files (reconf, reconf-lcm).")

include(CPack)
