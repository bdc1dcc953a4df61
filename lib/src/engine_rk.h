/* An embedded explicit Runge-Kutta integrator for the leak ODE
 * (library-internal; engine.h's RC_LEAK_INTEGRATOR_RK, docs/performance.md,
 * "Integrators for the leak ODE").
 *
 * Every entry (one particle of one engine) is its own scalar autonomous ODE
 * dA/dt = F(A) with its own C_P, C_N and load, so each gets its own step
 * size and its own error test instead of sharing one CVODE system:
 *  1. pack the moving entries (running, below A_L,max) in block order;
 *  2. one pass per stage evaluates the right-hand side of every still
 *     active entry at its own step (vectorised over the entries, block by
 *     block);
 *  3. one pass tests each entry's error, accepts or rejects its step and
 *     chooses its next step size (shortened to land on the saturation
 *     kink, and to end at the step's duration);
 *  4. entries that reached the duration or A_L,max leave the active set
 *     (compaction keeps the block order), until none is left.
 * All memory is allocated at create; a call allocates nothing. */
#ifndef RECONF_ENGINE_RK_H
#define RECONF_ENGINE_RK_H

#include <stddef.h>

#include "engine_kernel.h"
#include "reconf/status.h"

typedef struct leak_rk leak_rk_t;

/* Workspace for up to `length` entries with the pair `method` (DP54, the
 * only one); NULL on allocation failure, a zero length or another method. */
leak_rk_t *leak_rk_create(size_t length, rc_leak_integrator_t method);

/* Free everything; NULL is accepted. */
void leak_rk_destroy(leak_rk_t *rk);

/* The leak ODE of `blocks` blocks of `block_length` entries each (entry k
 * with kernel[k / block_length], which must outlive the call), over
 * `duration_s` seconds, with the mixed error test |err| <= abs_tol +
 * rel_tol |A| on every entry's every step. Running entries below their
 * block's A_L,max are integrated without the hold and written back
 * unclamped (at or above A_L,max once reached: the caller clamps); others
 * are left as they are. blocks * block_length <= the create length.
 * RC_E_SOLVER, with `leak_m2` unchanged, when an entry's step cannot meet
 * the test (a non-finite rate) within the round limit. *rounds: the number
 * of step rounds (passes of every stage) taken. */
rc_status_t leak_rk_integrate(leak_rk_t *rk, const leak_kernel_t *kernel, size_t blocks,
                              size_t block_length, double *leak_m2, const double *c_p,
                              const double *c_n, const double *share_kw,
                              const unsigned char *running, double duration_s, double rel_tol,
                              double abs_tol, long *rounds);

#endif
