# The core library: the system, its models, the planner. It links no
# transport; the LCM glue is the adapter library in lcm/. Installed and
# exported as reconf::reconf (packaging/CMakeLists.txt).
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/reconf/version.h @ONLY)
add_library(reconf STATIC
  src/advice.c
  src/arena.c
  src/clock.c
  src/constraints.c
  src/engine.c
  src/engine_rk.c
  src/engine_vector.c
  src/explain.c
  src/greedy.c
  src/demand.c
  src/mission.c
  src/monitor.c
  src/motor.c
  src/parallel.c
  src/parallel_powerchain.c
  src/particles.c
  src/exact.c
  src/greedy_seed.c
  src/improve.c
  src/kind.c
  src/kinds/battery_eol.c
  src/kinds/boost_leak.c
  src/kinds/centrifugal_pump.c
  src/kinds/eccentricity.c
  src/kinds/paris_crack.c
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
# The leak-ODE integration (its right-hand side and CVODE's vector operations
# on the particles) is most of a decision on systems with generators. GCC
# vectorises those loops at -O3 and not at the -O2 of RelWithDebInfo or of a
# distribution's flags, and the right-hand side's selects only where it may
# assume that floating-point operations do not trap (reconf never reads the
# exception flags), so these two files get -O3 -fno-trapping-math in every
# optimised build (docs/performance.md, "The leak right-hand side").
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/engine.c src/engine_vector.c PROPERTIES
    COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3;-fno-trapping-math>")
  # The Runge-Kutta pair's step-size rule takes square roots in its pass over
  # the entries; reconf never reads errno either, and with it set by sqrt the
  # pass has a call and a branch per entry.
  set_source_files_properties(src/engine_rk.c PROPERTIES
    COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3;-fno-trapping-math;-fno-math-errno>")
endif()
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
