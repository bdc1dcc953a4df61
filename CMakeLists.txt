cmake_minimum_required(VERSION 3.16)
project(reconf VERSION 0.2.0 DESCRIPTION "Predictive reconfiguration by MCTSUP" LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# What to build (docs/packaging.md). Without LCM there is no reconfd, no
# reconf::lcm, and reconf-sim has no --policy daemon; the tests need all.
option(RECONF_BUILD_TESTS "Build the unit and command-line tests" ON)
option(RECONF_BUILD_APPS "Build reconf-sim, reconf-bench, reconf-reference (and reconfd)" ON)
option(RECONF_WITH_LCM "Build the LCM message types, the adapter reconf::lcm and reconfd" ON)
option(RECONF_BUILD_PYTHON "Build the Python extension module (python/; pip sets it)" OFF)
if(RECONF_BUILD_TESTS AND NOT (RECONF_BUILD_APPS AND RECONF_WITH_LCM))
  message(FATAL_ERROR "RECONF_BUILD_TESTS needs RECONF_BUILD_APPS and RECONF_WITH_LCM "
                      "(the tests run the apps and reconfd): add -DRECONF_BUILD_TESTS=OFF")
endif()
include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)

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
# Line and branch coverage of the unit tests (tools/coverage, docs/testing.md):
# gcc --coverage on every target, read by gcovr. Meant for a Debug build
# without sanitizers, where every source line keeps its own code. The
# counters are updated atomically: the root-parallel planner and the daemon
# run the same code on several threads, and plain increments lose counts
# there (gcov then reports negative branch counts).
option(RECONF_COVERAGE "Build everything with gcc --coverage (tools/coverage)" OFF)
if(RECONF_COVERAGE)
  if(RECONF_SANITIZE OR RECONF_SANITIZE_THREAD)
    message(FATAL_ERROR "RECONF_COVERAGE is not meant to be combined with the sanitizers")
  endif()
  add_compile_options(--coverage -fprofile-update=atomic)
  add_link_options(--coverage)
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
if(RECONF_BUILD_TESTS)
  pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
endif()
if(RECONF_WITH_LCM)
  find_package(LCM REQUIRED MODULE) # cmake/FindLCM.cmake: LCM::lcm
endif()

# The project's own code is strict; generated code gets its own flags.
function(reconf_strict target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()

# An installed static library: with GCC's LTO its objects also carry machine
# code (fat objects), so that programs built without LTO, or by another
# compiler, can link it; the project's own programs still get LTO.
function(reconf_installable target)
  if(CMAKE_INTERPROCEDURAL_OPTIMIZATION AND CMAKE_C_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -ffat-lto-objects)
  endif()
endfunction()
# The extension module links the static core library: it must be PIC.
if(RECONF_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

enable_testing()
if(RECONF_WITH_LCM)
  add_subdirectory(lcmtypes)
endif()
add_subdirectory(lib)
if(RECONF_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(RECONF_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(RECONF_BUILD_PYTHON)
  add_subdirectory(python)
else() # pip's build installs the Python module alone
  add_subdirectory(packaging) # install rules, exported targets, reconf.pc, CPack
endif()

find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  file(GLOB_RECURSE RECONF_SOURCES CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/lib/*.[ch] ${PROJECT_SOURCE_DIR}/apps/*.[ch]
       ${PROJECT_SOURCE_DIR}/tests/*.[ch])
  add_custom_target(format COMMAND ${CLANG_FORMAT} -i ${RECONF_SOURCES}
                    COMMENT "clang-format over lib/, apps/ and tests/")
endif()
