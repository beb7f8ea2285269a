/* Stand-in for nxtOSEK lejos_nxj/src/nxtvm/platform/nxt/nxt_motors.h: speed_percent is the
 * PWM duty -100..100, brake 1 brakes and 0 floats. */
#ifndef __NXT_MOTORS_H__
#  define __NXT_MOTORS_H__

#  include "mytypes.h"

#  define NXT_N_MOTORS 3

int nxt_motor_get_count(U32 n);
void nxt_motor_set_count(U32 n, int count);
void nxt_motor_set_speed(U32 n, int speed_percent, int brake);
void nxt_motor_init(void);

#endif
