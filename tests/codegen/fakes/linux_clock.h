/* The fake CLOCK_MONOTONIC of the Linux targets' host tests: clock_gettime and
 * clock_nanosleep defined here take precedence over the C library's in the test program. */
#include <errno.h>
#include <time.h>

int clock_gettime(clockid_t id, struct timespec *ts)
{
    (void)id;
    ts->tv_sec = (time_t)(fake_now_ms / 1000);
    ts->tv_nsec = (long)(fake_now_ms % 1000) * 1000000L;
    return 0;
}

int clock_nanosleep(clockid_t id, int flags, const struct timespec *t, struct timespec *rem)
{
    unsigned long ms = (unsigned long)t->tv_sec * 1000UL + (unsigned long)(t->tv_nsec / 1000000L);
    (void)id;
    (void)rem;
    if (t->tv_nsec % 1000000L) printf("deadline not on a millisecond\n");
    fake_wait_until(flags == TIMER_ABSTIME ? ms : fake_now_ms + ms);
    return 0;
}

int nanosleep(const struct timespec *t, struct timespec *rem)
{
    (void)rem;
    fake_wait_until(fake_now_ms + (unsigned long)t->tv_sec * 1000UL + (unsigned long)(t->tv_nsec / 1000000L));
    return 0;
}
