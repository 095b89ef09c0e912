/* libjounce: event-driven simulation and nonlinear-mode analysis of piecewise-smooth
 * mechanical systems. This umbrella header includes every public module. */
#ifndef JOUNCE_JOUNCE_H
#define JOUNCE_JOUNCE_H

#include "jounce/ctx.h"
#include "jounce/export.h"
#include "jounce/figures.h"
#include "jounce/frc.h"
#include "jounce/hybrid.h"
#include "jounce/lapack.h"
#include "jounce/limits.h"
#include "jounce/mech.h"
#include "jounce/model.h"
#include "jounce/modes.h"
#include "jounce/nnm.h"
#include "jounce/nnm_file.h"
#include "jounce/nnm_param.h"
#include "jounce/outputs.h"
#include "jounce/ride.h"
#include "jounce/road.h"
#include "jounce/settle.h"
#include "jounce/sim.h"
#include "jounce/skeleton.h"
#include "jounce/system.h"

#endif
