# A project outside reconf that uses an installed reconf through its CMake
# package (tools/check_install configures it with CMAKE_PREFIX_PATH naming
# the install prefix). consumer links only the core, reconf::reconf;
# consumer_lcm the LCM adapter, reconf::lcm, when the installed reconf has
# it (not when it was built with RECONF_WITH_LCM=OFF).
cmake_minimum_required(VERSION 3.16)
project(reconf_consumer LANGUAGES C)

find_package(reconf 0.2 REQUIRED OPTIONAL_COMPONENTS lcm)

add_executable(consumer consumer.c)
target_link_libraries(consumer PRIVATE reconf::reconf)

# consumer_kind: the same with a unit kind of its own (docs/kinds.md).
add_executable(consumer_kind consumer.c linear_wear_kind.c)
target_compile_definitions(consumer_kind PRIVATE CONSUMER_KIND)
target_link_libraries(consumer_kind PRIVATE reconf::reconf)

if(reconf_lcm_FOUND)
  add_executable(consumer_lcm consumer.c)
  target_compile_definitions(consumer_lcm PRIVATE CONSUMER_LCM)
  target_link_libraries(consumer_lcm PRIVATE reconf::lcm)
endif()
