# The LCM adapter: library types to and from the generated message types,
# with every incoming field validated before use.
# Installed and exported as reconf::lcm (packaging/CMakeLists.txt).
add_library(reconf_lcm STATIC advice_message.c messages.c wire.c)
add_library(reconf::lcm ALIAS reconf_lcm)
target_include_directories(reconf_lcm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(reconf_lcm PUBLIC reconf reconf_lcmtypes)
set_target_properties(reconf_lcm PROPERTIES EXPORT_NAME lcm)
reconf_strict(reconf_lcm)
reconf_installable(reconf_lcm)
