/* Stand-in for brickOS 0.9.0 include/tm.h: the task types unistd.h names. */
#ifndef __tm_h__
#define __tm_h__

#include <config.h>
#include <mem.h>

typedef volatile unsigned char tflags_t;
typedef unsigned char priority_t;
typedef unsigned long wakeup_t;
typedef signed int tid_t;

#define PRIO_LOWEST  1
#define PRIO_NORMAL 10
#define PRIO_HIGHEST 20
#define DEFAULT_STACK_SIZE 512

#endif
