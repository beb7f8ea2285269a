/* Fake nxtOSEK for the host build of the nxt glue (see fake_common.h). The sonar behaves as
 * nxtOSEK's ecrobot_get_sonar_sensor: each call returns what the transaction started by the
 * previous call read (0 before any), a transaction takes FAKE_I2C_MS, and a failed one (a step
 * in FAKE_FAIL) leaves -1 as nxtOSEK's "not connected". FAKE_READINGS are the distances in cm
 * (or the light sensor's A/D value). */
#include "fake_common.h"

extern void ecrobot_device_initialize(void);
extern void TaskMainOSEK_Task_Background(void);

static long sonar_state[4] = {-1, -1, -1, -1};
static long sonar_data[4];
static unsigned long sonar_started[4];
static int sonar_busy[4];
static int sonar_fail[4];

unsigned long systick_get_ms(void) { return fake_now_ms; }
void systick_wait_ms(unsigned long ms) { fake_wait_until(fake_now_ms + ms); }

void nxt_motor_set_speed(unsigned long n, int speed_percent, int brake)
{
    printf("nxt_motor_set_speed %lu %d %d\n", n, speed_percent, brake);
    fake_work();
}

void ecrobot_set_light_sensor_active(unsigned char p) { printf("light_active %u\n", p); }
void ecrobot_set_light_sensor_inactive(unsigned char p) { printf("light_inactive %u\n", p); }
unsigned short ecrobot_get_light_sensor(unsigned char p) { (void)p; return (unsigned short)fake_reading(); }

void ecrobot_init_sonar_sensor(unsigned char p) { printf("init_sonar %u\n", p); }
void ecrobot_term_sonar_sensor(unsigned char p) { printf("term_sonar %u\n", p); }

long ecrobot_get_sonar_sensor(unsigned char p)
{
    if (sonar_busy[p] && fake_now_ms - sonar_started[p] >= (unsigned long)fake_env("FAKE_I2C_MS", 10)) {
        sonar_busy[p] = 0;
    }
    if (!sonar_busy[p]) {
        sonar_state[p] = sonar_fail[p] ? -1 : sonar_data[p];
        sonar_data[p] = fake_reading();  /* what the transaction started now will read */
        sonar_fail[p] = fake_fails(fake_step);
        sonar_started[p] = fake_now_ms;
        sonar_busy[p] = 1;
    }
    printf("get_sonar %u -> %ld\n", p, sonar_state[p]);
    return sonar_state[p];
}

unsigned char TerminateTask(void) { return 0; }

int main(void)
{
    ecrobot_device_initialize();
    TaskMainOSEK_Task_Background();
    return 1;
}
