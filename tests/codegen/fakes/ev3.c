/* Fake ev3dev-c for the host build of the ev3 glue (see fake_common.h); get_sensor_value
 * fails (returns 0, stores 0) on the steps in FAKE_FAIL. */
#include "fake_common.h"
#include "linux_clock.h"
#include <stdbool.h>
#include <stdint.h>

int ev3_init(void) { return 1; }
void ev3_uninit(void) { printf("ev3_uninit\n"); }
int ev3_sensor_init(void) { return 4; }
int ev3_tacho_init(void) { return 2; }

bool ev3_search_sensor_plugged_in(uint8_t port, uint8_t extport, uint8_t *sn, uint8_t from)
{
    (void)extport;
    (void)from;
    *sn = (uint8_t)(port - '1');
    return true;
}

bool ev3_search_tacho_plugged_in(uint8_t port, uint8_t extport, uint8_t *sn, uint8_t from)
{
    (void)extport;
    (void)from;
    *sn = (uint8_t)(port - 'A');
    return true;
}

size_t set_sensor_mode_inx(uint8_t sn, uint8_t mode) { printf("set_sensor_mode_inx %u %u\n", sn, mode); return 1; }

size_t get_sensor_value(uint8_t inx, uint8_t sn, int *buf)
{
    (void)inx;
    (void)sn;
    if (fake_fails(fake_step)) {
        *buf = 0;
        return 0;
    }
    *buf = (int)fake_reading();
    return 2;
}

size_t set_tacho_speed_sp(uint8_t sn, int v) { printf("set_tacho_speed_sp %u %d\n", sn, v); fake_work(); return 1; }
size_t set_tacho_command_inx(uint8_t sn, uint8_t c) { printf("set_tacho_command_inx %u %u\n", sn, c); return 1; }
