/* Fake Khepera BIOS/KOS for the host build of the khepera glue (see fake_common.h). */
#include "fake_common.h"

typedef struct { unsigned long oProximitySensor[8]; } IRSENSOR;
static IRSENSOR table;

static void load_inputs(void)
{
    int k;
    for (k = 0; k < 8; k++) table.oProximitySensor[k] = (unsigned long)fake_reading();
}

void sens_reset(void) { load_inputs(); }
void mot_reset(void) {}
IRSENSOR *sens_get_pointer(void) { return &table; }
long mot_new_speed_2m(long a, long b) { printf("mot_new_speed_2m %ld %ld\n", a, b); fake_work(); fake_work(); return 0; }
unsigned long tim_get_ticcount(void) { return fake_now_ms; }
void tim_suspend_task(unsigned long ms) { fake_wait_until(fake_now_ms + ms); load_inputs(); }
