# One cmocka test program per library module (tests/test_<module>.c), plus
# command-line tests of the applications (tests/cli/*.sh).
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
  add_test(NAME unit.${module} COMMAND test_${module})
endfunction()

file(GLOB RECONF_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(source ${RECONF_UNIT_TESTS})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX REPLACE "^test_" "" module ${name})
  reconf_unit_test(${module})
endforeach()

file(GLOB RECONF_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${RECONF_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE_DIR:reconf-sim>
           ${PROJECT_SOURCE_DIR})
endforeach()
target_compile_definitions(test_scenario PRIVATE RECONF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Load tests run alone, so that the rest of the suite does not take their CPU
# (their figures are still checked with margins, never as timed asserts).
foreach(load_test daemon_flood hostile_packets daemon_restart)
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
endif()
