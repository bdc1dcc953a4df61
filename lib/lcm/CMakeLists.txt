# The LCM adapter: library types to and from the generated message types,
# with every incoming field validated before use.
add_library(reconf_lcm STATIC messages.c wire.c)
target_include_directories(reconf_lcm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(reconf_lcm PUBLIC reconf reconf_lcmtypes)
reconf_strict(reconf_lcm)
