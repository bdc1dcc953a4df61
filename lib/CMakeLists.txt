add_library(reconf STATIC
  src/arena.c
  src/engine.c
  src/engine_vector.c
  src/greedy.c
  src/messages.c
  src/mission.c
  src/monitor.c
  src/parallel.c
  src/motor.c
  src/particles.c
  src/planner.c
  src/propulsion.c
  src/rng.c
  src/scenario.c
  src/status.c
  src/vessel.c
)
target_include_directories(reconf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(reconf
  PUBLIC m reconf_lcmtypes Threads::Threads
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunnonlinsolfixedpoint_shared PkgConfig::INIH)
reconf_strict(reconf)
