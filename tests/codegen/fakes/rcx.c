/* Fake brickOS for the host build of the rcx glue (see fake_common.h). */
#include "fake_common.h"

volatile unsigned AD_A, AD_B, AD_C, AD_D;
volatile unsigned char PORT6;
unsigned char ds_activation;

static void load_inputs(void)
{
    AD_A = AD_B = AD_C = (unsigned)fake_reading();
}

static int input_of(volatile unsigned *s)
{
    return s == &AD_C ? 1 : s == &AD_B ? 2 : s == &AD_A ? 3 : 0;
}

void ds_active(volatile unsigned *s) { printf("ds_active %d\n", input_of(s)); load_inputs(); }
void ds_passive(volatile unsigned *s) { printf("ds_passive %d\n", input_of(s)); load_inputs(); }

void motor_a_dir(int d) { printf("motor_a_dir %d\n", d); }
void motor_c_dir(int d) { printf("motor_c_dir %d\n", d); }
void motor_a_speed(unsigned char s) { printf("motor_a_speed %u\n", s); fake_work(); }
void motor_c_speed(unsigned char s) { printf("motor_c_speed %u\n", s); fake_work(); }

unsigned long get_system_up_time(void) { return fake_now_ms; }

unsigned int msleep(unsigned int ms)
{
    fake_wait_until(fake_now_ms + ms);
    load_inputs();
    return 0;
}
