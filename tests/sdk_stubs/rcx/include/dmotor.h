/* Stand-in for brickOS 0.9.0 include/dmotor.h (see ../../README.md). With CONF_VIS the
 * motor_*_dir functions are extern in brickOS too; motor_*_speed are extern inline there
 * (they store the speed in dm_X.access.c.delta) and declared here. */
#ifndef __dmotor_h__
#define __dmotor_h__

#include <config.h>

#ifdef CONF_DMOTOR

typedef enum {
  off = 0,
  fwd = 1,
  rev = 2,
  brake = 3
} MotorDirection;

#define MIN_SPEED 0
#define MAX_SPEED 255

void motor_a_dir(MotorDirection dir);
void motor_b_dir(MotorDirection dir);
void motor_c_dir(MotorDirection dir);
void motor_a_speed(unsigned char speed);
void motor_b_speed(unsigned char speed);
void motor_c_speed(unsigned char speed);

#endif
#endif
