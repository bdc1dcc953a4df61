/* The library's version, compiled in from the generated reconf/version.h
 * (project(VERSION) in CMakeLists.txt), for programs that must know which
 * library they linked rather than which header they saw. */
#include "reconf/version.h"

const char *rc_version_string(void) { return RC_VERSION_STRING; }
