/* Stand-in for brickOS 0.9.0 include/dsensor.h (see ../../README.md). brickOS defines
 * ds_active/ds_passive as extern inline functions on its activation mask; here they are
 * declared, with the same signatures. */
#ifndef __dsensor_h__
#define __dsensor_h__

#include <config.h>

#ifdef CONF_DSENSOR

#include <sys/h8.h>
#include <sys/bitops.h>

#define SENSOR_1 AD_C
#define SENSOR_2 AD_B
#define SENSOR_3 AD_A
#define BATTERY  AD_D

#define LIGHT_RAW_BLACK 0xffc0
#define LIGHT_RAW_WHITE 0x5080

#define LIGHT(a)  (147 - ds_scale(a)/7)
#define LIGHT_MAX LIGHT(LIGHT_RAW_WHITE)

#define TOUCH(a) ((unsigned int)(a) < 0x8000)

#define ds_scale(x)   ((unsigned int)(x)>>6)
#define ds_unscale(x) ((unsigned int)(x)<<6)

extern unsigned char ds_activation;

void ds_active(volatile unsigned *sensor);
void ds_passive(volatile unsigned *sensor);

#endif
#endif
