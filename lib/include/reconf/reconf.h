/* reconf: predictive reconfiguration by MCTS with Uncertainty Propagation.
 * The one header an application includes. */
#ifndef RECONF_RECONF_H
#define RECONF_RECONF_H

#include "reconf/arena.h"
#include "reconf/clock.h"
#include "reconf/advice.h"
#include "reconf/constraints.h"
#include "reconf/demand.h"
#include "reconf/engine.h"
#include "reconf/greedy.h"
#include "reconf/lowdisc.h"
#include "reconf/mission.h"
#include "reconf/monitor.h"
#include "reconf/motor.h"
#include "reconf/particles.h"
#include "reconf/planner.h"
#include "reconf/parallel.h"
#include "reconf/model.h"
#include "reconf/powerchain.h"
#include "reconf/rollout.h"
#include "reconf/rng.h"
#include "reconf/scenario.h"
#include "reconf/simulation.h"
#include "reconf/status.h"
#include "reconf/system.h"
#include "reconf/vessel.h"
#include "reconf/version.h"

#endif
