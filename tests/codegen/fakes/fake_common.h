/* Shared by the fake SDKs of the host glue tests: the scenario from the environment and a
 * fake clock in milliseconds.
 *   FAKE_STEPS     waits after which the program exits (0)
 *   FAKE_WORK_MS   ms the clock advances while the loop works (half at each wheel command)
 *   FAKE_READINGS  comma-separated reading for step 0, 1, ...; the last one repeats
 *   FAKE_FAIL      comma-separated steps whose sensor read fails
 * Every call the glue makes is printed to stdout, one line each. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static unsigned long fake_now_ms = 5000;
static int fake_step = 0;

static long fake_env(const char *name, long dflt)
{
    const char *s = getenv(name);
    return s ? atol(s) : dflt;
}

static long fake_list(const char *name, int index, long dflt)
{
    const char *s = getenv(name);
    long v = dflt;
    int i = 0;
    if (!s || !*s) return dflt;
    for (;;) {
        v = atol(s);
        if (i == index) return v;
        s = strchr(s, ',');
        if (!s) return v;
        s++;
        i++;
    }
}

static int fake_fails(int step)
{
    const char *s = getenv("FAKE_FAIL");
    if (!s || !*s) return 0;
    for (;;) {
        if (atol(s) == step) return 1;
        s = strchr(s, ',');
        if (!s) return 0;
        s++;
    }
}

static long fake_reading(void)
{
    return fake_list("FAKE_READINGS", fake_step, 0);
}

static int fake_work_calls = 0;

/* half a step's work: every glue makes two wheel commands a step (or calls this twice) */
static void fake_work(void)
{
    fake_now_ms += (unsigned long)fake_list("FAKE_WORK_MS", fake_work_calls / 2, 0) / 2;
    fake_work_calls++;
}

/* a wait until absolute time t_ms: print it, advance the clock, end the run after FAKE_STEPS */
static void fake_wait_until(unsigned long t_ms)
{
    printf("wait from %lu until %lu\n", fake_now_ms, t_ms);
    if (t_ms > fake_now_ms) fake_now_ms = t_ms;
    fake_step++;
    if (fake_step >= fake_env("FAKE_STEPS", 5)) {
        fflush(stdout);
        exit(0);
    }
}
