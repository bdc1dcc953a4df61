# The core library: the system, its models, the planner. It links no
# transport; the LCM glue is the adapter library in lcm/.
add_library(reconf STATIC
  src/arena.c
  src/engine.c
  src/engine_vector.c
  src/explain.c
  src/greedy.c
  src/mission.c
  src/monitor.c
  src/motor.c
  src/parallel.c
  src/particles.c
  src/greedy_seed.c
  src/improve.c
  src/planner.c
  src/powerchain.c
  src/rng.c
  src/rollout.c
  src/scenario.c
  src/simulation.c
  src/status.c
  src/system.c
  src/vessel.c
)
target_include_directories(reconf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(reconf
  PUBLIC m Threads::Threads
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunnonlinsolfixedpoint_shared PkgConfig::INIH)
reconf_strict(reconf)

if(RECONF_WITH_LCM)
  add_subdirectory(lcm)
endif()
