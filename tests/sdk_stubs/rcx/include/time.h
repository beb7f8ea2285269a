/* Stand-in for brickOS 0.9.0 include/time.h (see ../../README.md). */
#ifndef __time_h__
#define __time_h__

#include <config.h>

#ifdef CONF_TIME

typedef unsigned long time_t;

#define TICK_IN_MS    1
#define TICKS_PER_SEC 1000
#define SECS_TO_TICKS(a)  ((a)*TICKS_PER_SEC)
#define MSECS_TO_TICKS(a) ((a)/TICK_IN_MS)

time_t get_system_up_time(void);

#endif
#endif
