# Cross-compiling reconf (and its dependencies, tools/cross) for 64-bit ARM
# Linux with Debian's gcc-aarch64-linux-gnu. The libraries the target needs
# (SUNDIALS, LCM, cmocka, libinih, GLib) live in a sysroot that tools/cross
# makes, build/cross/aarch64/sysroot by default (RECONF_CROSS_SYSROOT to
# change); the C library comes with the cross compiler. Programs are found on
# the host only, so lcm-gen is the host's (liblcm-bin). Tests run under
# qemu-aarch64 with the sysroot as its library prefix (-L).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)

if(NOT RECONF_CROSS_SYSROOT)
  if(DEFINED ENV{RECONF_CROSS_SYSROOT})
    set(RECONF_CROSS_SYSROOT $ENV{RECONF_CROSS_SYSROOT})
  else()
    get_filename_component(RECONF_CROSS_SYSROOT
                           ${CMAKE_CURRENT_LIST_DIR}/../../build/cross/aarch64/sysroot ABSOLUTE)
  endif()
endif()
set(RECONF_CROSS_SYSROOT ${RECONF_CROSS_SYSROOT} CACHE PATH "aarch64 sysroot made by tools/cross")
# try_compile projects see only the variables named here.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES RECONF_CROSS_SYSROOT)

set(CMAKE_FIND_ROOT_PATH ${RECONF_CROSS_SYSROOT} /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# The libraries' own dependencies (LCM's GLib, GLib's PCRE2) are resolved at
# link time in the sysroot, at run time by qemu's prefix.
set(reconf_cross_libs ${RECONF_CROSS_SYSROOT}/usr/lib:${RECONF_CROSS_SYSROOT}/usr/lib/aarch64-linux-gnu)
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,-rpath-link,${reconf_cross_libs}")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "-Wl,-rpath-link,${reconf_cross_libs}")

# pkg-config (inih, cmocka) reads only the sysroot's .pc files.
set(ENV{PKG_CONFIG_LIBDIR}
    ${RECONF_CROSS_SYSROOT}/usr/lib/pkgconfig:${RECONF_CROSS_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${RECONF_CROSS_SYSROOT}/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_SYSROOT_DIR} ${RECONF_CROSS_SYSROOT})
set(ENV{PKG_CONFIG_PATH} "")

find_program(RECONF_QEMU qemu-aarch64)
if(RECONF_QEMU)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${RECONF_QEMU} -L ${RECONF_CROSS_SYSROOT})
endif()
