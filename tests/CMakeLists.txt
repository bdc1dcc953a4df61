# One cmocka test program per library module (tests/test_<module>.c), plus
# command-line tests of the applications (tests/cli/*.sh).

# The command-line tests run the programs from bash. Cross-compiled
# (cmake/toolchains/), they get a tree of wrappers that start each program
# through the emulator (qemu-aarch64), laid out as the build tree is.
set(RECONF_CLI_BIN $<TARGET_FILE_DIR:reconf-sim>)
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  set(RECONF_CLI_BIN ${CMAKE_BINARY_DIR}/emulated/apps)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR "\" \"" emulator)
  # One wrapper for every program apps/ builds: the list is the build's own
  # (the executables of that directory, which is configured before this
  # one), not a copy kept here, which a program added later would miss
  # (reconf-propagation did: cli.particle_set found no wrapper). tools/cross
  # --smoke checks that every program in the built apps/ has its wrapper.
  get_property(apps_targets DIRECTORY ${PROJECT_SOURCE_DIR}/apps PROPERTY BUILDSYSTEM_TARGETS)
  set(programs)
  foreach(target ${apps_targets})
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "EXECUTABLE")
      list(APPEND programs ${target})
    endif()
  endforeach()
  # test_daemon too (tests/cli/daemon_flood.sh runs ../tests/test_daemon). It
  # is defined below, after this block, so it is looked for by its source.
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_daemon.c)
    list(APPEND programs test_daemon)
  endif()
  foreach(program ${programs})
    set(wrapper ${RECONF_CLI_BIN}/${program})
    if(program STREQUAL "test_daemon") # tests/cli/daemon_flood.sh: ../tests/
      set(wrapper ${CMAKE_BINARY_DIR}/emulated/tests/${program})
    endif()
    file(GENERATE OUTPUT ${wrapper}
         CONTENT "#!/bin/sh\nexec \"${emulator}\" \"$<TARGET_FILE:${program}>\" \"$@\"\n"
         FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE)
  endforeach()
endif()

function(reconf_unit_test module)
  add_executable(test_${module} test_${module}.c)
  target_link_libraries(test_${module} PRIVATE reconf reconf_lcm PkgConfig::CMOCKA)
  if(TARGET reconf_${module}) # an application's core, e.g. reconf_daemon
    target_link_libraries(test_${module} PRIVATE reconf_${module})
    target_include_directories(test_${module} PRIVATE ${PROJECT_SOURCE_DIR}/apps)
  endif()
  if(EXISTS ${PROJECT_SOURCE_DIR}/lib/src/${module}.h) # a library-internal module
    target_include_directories(test_${module} PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
    target_link_libraries(test_${module} PRIVATE SUNDIALS::cvode_shared
                                                 SUNDIALS::nvecserial_shared)
  endif()
  reconf_strict(test_${module})
  # The tests read and set a built-in unit's numbers through its kind's
  # struct (BOOST() and ECC() in system_fixture.h) for brevity; the library
  # copies blocks instead (kind.h), as C's effective-type rules require, so
  # only the tests need the compiler told that such casts alias.
  if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(test_${module} PRIVATE -fno-strict-aliasing)
  endif()
  add_test(NAME unit.${module} COMMAND test_${module})
  set_tests_properties(unit.${module} PROPERTIES LABELS quick) # tools/test --quick
endfunction()

file(GLOB RECONF_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(source ${RECONF_UNIT_TESTS})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX REPLACE "^test_" "" module ${name})
  reconf_unit_test(${module})
endforeach()

# The command-line tests. No verdict depends on the machine's speed
# (docs/testing.md, "Time in tests"), so they run the same natively, under
# the sanitizers and under emulation. In the sanitized build and under
# emulation they get RECONF_TEST_SMALL=1: the tests that replay many
# missions then plan them with small budgets (tests/cli/common.bash,
# small_or), since those builds need the code paths (and, under qemu, the
# target's arithmetic), not the release run's figures again.
# tools/test --quick runs every unit test and the command-line tests that
# take seconds: all but these, which replay many missions or run loads
# (each 5 s to 3 minutes in the release build; docs/testing.md).
set(RECONF_SLOW_CLI_TESTS advice all_scenarios daemon_advice daemon_flood daemon_restart_uncertain
    daemon_restart_sea_states daemon_scenarios example_systems hostile_packets objectives
    sea_states suite_regression uncertain_demand unmeetable_mission)
function(reconf_cli_test name)
  add_test(NAME cli.${name} COMMAND bash ${ARGN})
  if(RECONF_SANITIZE OR (CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR))
    set_tests_properties(cli.${name} PROPERTIES ENVIRONMENT RECONF_TEST_SMALL=1)
  endif()
  if(NOT name IN_LIST RECONF_SLOW_CLI_TESTS)
    set_tests_properties(cli.${name} PROPERTIES LABELS quick)
  endif()
endfunction()

file(GLOB RECONF_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${RECONF_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  reconf_cli_test(${name} ${script} ${RECONF_CLI_BIN} ${PROJECT_SOURCE_DIR})
endforeach()
target_compile_definitions(test_scenario PRIVATE RECONF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(test_planner PRIVATE RECONF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(test_exact PRIVATE RECONF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The restart on other systems and missions, whose state files hold more:
# constraints (docs/constraints.md) make a decision depend on the history of
# decisions before it; uncertain speeds and sea states (docs/demand.md) must be
# restored, or the restarted daemon plans the mission as known. Each time the
# decisions after the restart must be those of the undisturbed run.
if(TEST cli.daemon_restart)
  foreach(variant constrained uncertain sea_states)
    reconf_cli_test(daemon_restart_${variant} ${CMAKE_CURRENT_SOURCE_DIR}/cli/daemon_restart.sh
                    ${RECONF_CLI_BIN} ${PROJECT_SOURCE_DIR} 2
                    ${PROJECT_SOURCE_DIR}/scenarios/reference_${variant}.ini)
  endforeach()
endif()

# Load tests run alone, so that the rest of the suite does not take their CPU
# (their figures are still checked with margins, never as timed asserts).
foreach(load_test daemon_flood hostile_packets daemon_restart daemon_restart_constrained
                  daemon_restart_uncertain daemon_restart_sea_states)
  if(TEST cli.${load_test})
    set_tests_properties(cli.${load_test} PROPERTIES RUN_SERIAL TRUE)
  endif()
endforeach()

# lcm-spy finds the reconf types in the types jar (tests/java/SpyTypes.java),
# when the jar is built (RECONF_LCM_JAVA, lcmtypes/CMakeLists.txt).
if(TARGET reconf_lcmtypes_jar)
  include(UseJava)
  add_jar(spy_types_check SOURCES java/SpyTypes.java
          INCLUDE_JARS ${RECONF_LCM_JAR} reconf_lcmtypes_jar)
  add_test(NAME unit.lcmtypes_java
           COMMAND ${Java_JAVA_EXECUTABLE} -Djava.awt.headless=true -cp
                   "${RECONF_LCM_JAR}:${RECONF_LCMTYPES_JAR}:${CMAKE_CURRENT_BINARY_DIR}/spy_types_check.jar"
                   SpyTypes)
  set_tests_properties(unit.lcmtypes_java PROPERTIES LABELS quick)
endif()

# Under emulation reconfd plans 10 to 20 times slower than the host: the flood
# test's real-time figures (1000 estimates a second for 5 s, each decision
# within the 500 ms age limit plus the longest plan) cannot hold there, so it
# is disabled, and ctest lists it as such (docs/cross.md).
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR AND TEST cli.daemon_flood)
  set_tests_properties(cli.daemon_flood PROPERTIES DISABLED TRUE)
endif()

