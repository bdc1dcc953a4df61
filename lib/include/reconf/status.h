/* Status codes returned by every fallible reconf call. */
#ifndef RECONF_STATUS_H
#define RECONF_STATUS_H

/* One enum for the whole library; 0 is success, everything else an error. */
typedef enum {
  RC_OK = 0,
  RC_E_INVALID_ARG,   /* a NULL pointer, or a value outside its documented range */
  RC_E_NO_MEMORY,     /* a caller-supplied buffer or arena is too small */
  RC_E_CAPACITY,      /* a count exceeds a capacity fixed at init */
  RC_E_SIZE_MISMATCH, /* two objects that must agree in size do not */
  RC_E_SOLVER,        /* the ODE solver (CVODE) reported a failure */
  RC_E_PARSE,         /* malformed input text (scenario file, number) */
  RC_E_UNKNOWN_KEY,   /* a scenario section or key that does not exist */
  RC_E_NOT_FOUND,     /* a named item (policy, configuration) is unknown */
  RC_E_STATE,         /* the call is not valid in the object's current state */
  RC_E_DEADLINE,      /* the deadline passed before any answer existed */
  RC_E_CANCELLED      /* the caller cancelled before any answer existed */
} rc_status_t;

/* A static, human-readable description of `status`; never NULL. */
const char *rc_strerror(rc_status_t status);

#endif
