# Find LCM's C library and headers: LCM_FOUND and the imported target
# LCM::lcm. Not pkg-config: Debian's lcm.pc requires glib-2.0's .pc, which
# liblcm-dev does not pull in, while LCM's headers need nothing of glib.
# Installed next to reconfConfig.cmake, which uses it for reconf::lcm.
find_library(LCM_LIBRARY lcm)
find_path(LCM_INCLUDE_DIR lcm/lcm_coretypes.h)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(LCM REQUIRED_VARS LCM_LIBRARY LCM_INCLUDE_DIR)
mark_as_advanced(LCM_LIBRARY LCM_INCLUDE_DIR)
if(LCM_FOUND AND NOT TARGET LCM::lcm)
  add_library(LCM::lcm UNKNOWN IMPORTED)
  set_target_properties(LCM::lcm PROPERTIES
    IMPORTED_LOCATION "${LCM_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${LCM_INCLUDE_DIR}")
endif()
