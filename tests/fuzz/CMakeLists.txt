# libFuzzer harnesses (clang, -fsanitize=fuzzer,address,undefined): a project
# of its own over the main one, built by tools/fuzz into build/fuzz and
# never by the normal build (tests/CMakeLists.txt globs only test_*.c).
#   fuzz_scenario  rc_scenario_parse (lib/src/scenario.c)
#   fuzz_config    reconfd's --config file (apps/reconfd.c's parse_args)
#   fuzz_messages  every message type through the adapter's checked decoders
#                  and their reads (reconf/messages.h, reconf/wire.h), and
#                  through reconf-decisions --mcap's JSON (apps/topics_json.h)
#   fuzz_daemon    health estimates and missions through reconfd's core
#                  (apps/daemon.c) on LCM's in-process memq://
# fuzz_seeds writes the committed seed corpus (tests/fuzz/corpus/).
cmake_minimum_required(VERSION 3.16)
project(reconf_fuzz C)
set(RECONF_SANITIZE ON CACHE BOOL "" FORCE)
add_compile_options(-fsanitize=fuzzer-no-link)
add_link_options(-fsanitize=address,undefined)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../.. reconf)

foreach(harness scenario config messages daemon)
  add_executable(fuzz_${harness} fuzz_${harness}.c)
  if(harness STREQUAL "config" OR harness STREQUAL "daemon")
    target_link_libraries(fuzz_${harness} PRIVATE reconf_daemon)
  elseif(harness STREQUAL "messages")
    target_link_libraries(fuzz_${harness} PRIVATE reconf_topics)
  else()
    target_link_libraries(fuzz_${harness} PRIVATE reconf_lcm)
  endif()
  target_include_directories(fuzz_${harness} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../apps)
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
endforeach()
find_package(PkgConfig REQUIRED)
pkg_check_modules(FUZZ_INIH REQUIRED IMPORTED_TARGET inih) # the main project's is not visible here
target_link_libraries(fuzz_config PRIVATE PkgConfig::FUZZ_INIH)

add_executable(fuzz_seeds fuzz_seeds.c)
target_link_libraries(fuzz_seeds PRIVATE reconf_lcm)
