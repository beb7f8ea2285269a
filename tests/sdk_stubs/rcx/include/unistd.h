/* Stand-in for brickOS 0.9.0 include/unistd.h (see ../../README.md). */
#ifndef __unistd_h__
#define __unistd_h__

#include <tm.h>
#include <time.h>

#ifdef CONF_TM
extern tid_t execi(int (*code_start) (int, char **), int argc, char **argv,
                   priority_t priority, size_t stack_size);
extern void exit(int code) __attribute__((noreturn));
extern void yield(void);
extern wakeup_t wait_event(wakeup_t (*wakeup) (wakeup_t), wakeup_t data);
extern unsigned int sleep(unsigned int sec);
extern unsigned int msleep(unsigned int msec);
#endif

#endif
