/* Vector kernels for the engine module's CVODE integrator (library-internal).
 *
 * CVODE does all its arithmetic on the state vector through the N_Vector
 * operations table. Debian's SUNDIALS 6.4.1 ships the serial vector's
 * kernels compiled without optimisation (every element goes through the
 * stack), and at reconf's vector lengths those loops were most of the
 * integrator's time. rc_engine_vector_install() replaces, in one serial
 * vector's table, the operations CVODE's Adams method and the fixed-point
 * solver call per step with plain loops compiled with the project's flags.
 * Each keeps the documented meaning of the operation; element-wise ones give
 * bit-for-bit the serial vector's results. Install before CVodeInit: the
 * solver and the nonlinear solver clone the vector, table included. */
#ifndef RECONF_ENGINE_VECTOR_H
#define RECONF_ENGINE_VECTOR_H

#include <nvector/nvector_serial.h>

/* Replace the hot operations of serial vector `v` (its own table). */
void rc_engine_vector_install(N_Vector v);

#endif
