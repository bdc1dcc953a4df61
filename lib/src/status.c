#include "reconf/status.h"

const char *rc_strerror(rc_status_t status) {
  switch (status) {
  case RC_OK:
    return "success";
  case RC_E_INVALID_ARG:
    return "invalid argument";
  case RC_E_NO_MEMORY:
    return "buffer or arena too small";
  case RC_E_CAPACITY:
    return "count exceeds the capacity fixed at init";
  case RC_E_SIZE_MISMATCH:
    return "sizes do not match";
  case RC_E_SOLVER:
    return "ODE solver failure";
  case RC_E_PARSE:
    return "malformed input";
  case RC_E_UNKNOWN_KEY:
    return "unknown section or key";
  case RC_E_NOT_FOUND:
    return "unknown name";
  case RC_E_STATE:
    return "call not valid in the current state";
  case RC_E_DEADLINE:
    return "deadline passed before any answer existed";
  case RC_E_CANCELLED:
    return "cancelled before any answer existed";
  }
  return "unknown status code";
}
