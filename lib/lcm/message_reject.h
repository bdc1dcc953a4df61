/* Internal to reconf_lcm: the one way a message check refuses a message. */
#ifndef RECONF_LCM_MESSAGE_REJECT_H
#define RECONF_LCM_MESSAGE_REJECT_H

#include <stddef.h>

#include "reconf/status.h"

/* Write the printf-style reason into why[why_size] (when given) and return
 * RC_E_INVALID_ARG. */
rc_status_t rc_message_reject(char *why, size_t why_size, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
