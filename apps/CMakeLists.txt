add_library(reconf_app_common STATIC app_advice.c app_common.c app_options.c)
target_link_libraries(reconf_app_common PUBLIC reconf)
reconf_strict(reconf_app_common)

add_executable(reconf-sim reconf_sim.c)
target_link_libraries(reconf-sim PRIVATE reconf_app_common)
reconf_strict(reconf-sim)

add_executable(reconf-bench reconf_bench.c bench_suite.c)
target_link_libraries(reconf-bench PRIVATE reconf_suite)
reconf_strict(reconf-bench)

if(RECONF_WITH_LCM)
  # The systemd notification protocol, without libsystemd (sd_notify.h).
  add_library(reconf_sd_notify STATIC sd_notify.c)
  reconf_strict(reconf_sd_notify)

  # reconfd's core, a library so that tests can drive it in-process (memq://).
  add_library(reconf_daemon STATIC daemon.c daemon_link.c)
  target_link_libraries(reconf_daemon PUBLIC reconf_app_common reconf_lcm reconf_sd_notify)
  reconf_strict(reconf_daemon)

  add_executable(reconfd reconfd.c)
  target_link_libraries(reconfd PRIVATE reconf_daemon PkgConfig::INIH)
  reconf_strict(reconfd)

  target_link_libraries(reconf-sim PRIVATE reconf_daemon)
  add_executable(reconf-flood reconf_flood.c) # hostile packets for tests/cli/hostile_packets.sh
  target_link_libraries(reconf-flood PRIVATE reconf_lcm)
  reconf_strict(reconf-flood)

  # The decisions recorded in an LCM log, as CSV (tests/cli/lcm_replay.sh).
  add_executable(reconf-decisions reconf_decisions.c)
  target_link_libraries(reconf-decisions PRIVATE reconf_app_common reconf_lcm)
  reconf_strict(reconf-decisions)
else()
  # No LCM, no reconfd: reconf-sim's --policy daemon says so (daemon_link_none.c).
  target_sources(reconf-sim PRIVATE daemon_link_none.c)
endif()

# The plan-quality suite (docs/suite.md): its judge and the reference solver,
# which share nothing with the planner.
add_library(reconf_suite STATIC plan_eval.c suite.c)
target_link_libraries(reconf_suite PUBLIC reconf_app_common)
reconf_strict(reconf_suite)
add_executable(reconf-reference reconf_reference.c)
target_link_libraries(reconf-reference PRIVATE reconf_suite)
reconf_strict(reconf-reference)
# Random against Sobol prior sets (docs/propagation.md).
add_executable(reconf-propagation reconf_propagation.c)
target_link_libraries(reconf-propagation PRIVATE reconf_suite)
reconf_strict(reconf-propagation)
# One unit of a kind over a load profile, as CSV (docs/kinds.md; the
# agreement tests against ProgPy, tests/python/test_progpy_*.py).
add_executable(reconf-kind reconf_kind.c)
target_link_libraries(reconf-kind PRIVATE reconf_app_common)
reconf_strict(reconf-kind)
