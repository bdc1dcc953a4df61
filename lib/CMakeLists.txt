# The core library: the system, its models, the planner. It links no
# transport; the LCM glue is the adapter library in lcm/. Installed and
# exported as reconf::reconf (packaging/CMakeLists.txt).
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/reconf/version.h @ONLY)
add_library(reconf STATIC
  src/advice.c
  src/arena.c
  src/constraints.c
  src/engine.c
  src/engine_vector.c
  src/explain.c
  src/greedy.c
  src/demand.c
  src/mission.c
  src/monitor.c
  src/motor.c
  src/parallel.c
  src/particles.c
  src/greedy_seed.c
  src/improve.c
  src/lowdisc.c
  src/objective.c
  src/planner.c
  src/powerchain.c
  src/rng.c
  src/rollout.c
  src/scenario.c
  src/simulation.c
  src/status.c
  src/system.c
  src/version.c
  src/vessel.c
)
add_library(reconf::reconf ALIAS reconf)
target_include_directories(reconf PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(reconf
  PUBLIC m Threads::Threads
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunnonlinsolfixedpoint_shared PkgConfig::INIH)
reconf_strict(reconf)
reconf_installable(reconf)

if(RECONF_WITH_LCM)
  add_subdirectory(lcm)
endif()
