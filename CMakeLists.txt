cmake_minimum_required(VERSION 3.16)
project(reconf VERSION 0.1.0 DESCRIPTION "Predictive reconfiguration by MCTSUP" LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(RECONF_SANITIZE "Build everything with AddressSanitizer and UBSan" OFF)
option(RECONF_SANITIZE_THREAD "Build everything with ThreadSanitizer" OFF)
if(RECONF_SANITIZE_THREAD)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(RECONF_SANITIZE)
  set(RECONF_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
                             -fno-omit-frame-pointer)
  add_compile_options(${RECONF_SANITIZER_FLAGS})
  add_link_options(${RECONF_SANITIZER_FLAGS})
endif()

# Link-time optimisation in optimised builds: the per-particle model functions
# live in their own modules (engine, motor, propulsion) and are called in the
# planner's inner loops; LTO inlines them across those files.
include(CheckIPOSupported)
check_ipo_supported(RESULT RECONF_IPO_SUPPORTED OUTPUT RECONF_IPO_ERROR LANGUAGES C)
if(RECONF_IPO_SUPPORTED AND NOT RECONF_SANITIZE AND NOT RECONF_SANITIZE_THREAD
   AND NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
endif()

# SUNDIALS: the optimised build of `tools/cross sundials-host` when it is
# there (docs/cross.md: Debian's is compiled without optimisation), else
# Debian's libsundials-dev. Cross builds take the sysroot's.
option(RECONF_SUNDIALS_HOST "Prefer the SUNDIALS in RECONF_SUNDIALS_HOST_DIR when it is built" ON)
set(RECONF_SUNDIALS_HOST_DIR ${CMAKE_CURRENT_SOURCE_DIR}/build/sundials-host
    CACHE PATH "Where tools/cross sundials-host installs SUNDIALS")
if(RECONF_SUNDIALS_HOST AND NOT CMAKE_CROSSCOMPILING
   AND EXISTS ${RECONF_SUNDIALS_HOST_DIR}/.complete)
  set(reconf_sundials_dir ${RECONF_SUNDIALS_HOST_DIR}/lib/cmake/sundials)
  if(NOT SUNDIALS_DIR STREQUAL reconf_sundials_dir)
    unset(SUNDIALS_DIR CACHE) # found elsewhere before the host build existed
  endif()
  find_package(SUNDIALS 6 REQUIRED CONFIG PATHS ${reconf_sundials_dir} NO_DEFAULT_PATH)
else()
  if(SUNDIALS_DIR MATCHES "^${RECONF_SUNDIALS_HOST_DIR}")
    unset(SUNDIALS_DIR CACHE) # switched off, or removed
  endif()
  find_package(SUNDIALS 6 REQUIRED CONFIG)
endif()
message(STATUS "SUNDIALS ${SUNDIALS_VERSION}: ${SUNDIALS_DIR}")
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

# The project's own code is strict; generated code gets its own flags.
function(reconf_strict target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()

enable_testing()
add_subdirectory(lcmtypes)
add_subdirectory(lib)
add_subdirectory(apps)
add_subdirectory(tests)

find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  file(GLOB_RECURSE RECONF_SOURCES CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/lib/*.[ch] ${PROJECT_SOURCE_DIR}/apps/*.[ch]
       ${PROJECT_SOURCE_DIR}/tests/*.[ch])
  add_custom_target(format COMMAND ${CLANG_FORMAT} -i ${RECONF_SOURCES}
                    COMMENT "clang-format over lib/, apps/ and tests/")
endif()
