add_library(reconf_app_common STATIC app_common.c)
target_link_libraries(reconf_app_common PUBLIC reconf)
reconf_strict(reconf_app_common)

add_executable(reconf-sim reconf_sim.c)
target_link_libraries(reconf-sim PRIVATE reconf_app_common)
reconf_strict(reconf-sim)

add_executable(reconf-bench reconf_bench.c)
target_link_libraries(reconf-bench PRIVATE reconf_app_common)
reconf_strict(reconf-bench)
