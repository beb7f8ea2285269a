/* Stand-in for nxtOSEK 3.02 ecrobot/c/ecrobot_interface.h (see ../../README.md): the port
 * names and the device API the glue uses, with nxtOSEK's types. The real header also pulls in
 * the leJOS platform drivers (AT91SAM7.h, i2c.h, ...); of those only mytypes.h, systick.h and
 * nxt_motors.h are stood in for. */
#ifndef _ECROBOT_INTERFACE_H_
#define _ECROBOT_INTERFACE_H_

#include "mytypes.h"
#include "systick.h"
#include "nxt_motors.h"
#include "ecrobot_types.h"

typedef enum {
	NXT_PORT_A,
	NXT_PORT_B,
	NXT_PORT_C
} MOTOR_PORT_T;

typedef enum {
	NXT_PORT_S1,
	NXT_PORT_S2,
	NXT_PORT_S3,
	NXT_PORT_S4
} SENSOR_PORT_T;

#define LOWSPEED_9V 1
#define LOWSPEED    2

extern  S32 ecrobot_get_motor_rev(U8 port_id);
extern void ecrobot_set_motor_speed(U8 port_id, S8 speed);

/* raw A/D 0..1023 */
extern  U16 ecrobot_get_light_sensor(U8 port_id);
extern void ecrobot_set_light_sensor_active(U8 port_id);
extern void ecrobot_set_light_sensor_inactive(U8 port_id);

extern void ecrobot_init_i2c(U8 port_id, U8 type);
extern void ecrobot_term_i2c(U8 port_id);

/* cm 0..255, -1 when not connected; one I2C cycle late: each call returns the result of the
 * transaction the previous call started */
extern void ecrobot_init_sonar_sensor(U8 port_id);
extern  S32 ecrobot_get_sonar_sensor(U8 port_id);
extern void ecrobot_term_sonar_sensor(U8 port_id);

extern  U32 ecrobot_get_systick_ms(void);

extern void ecrobot_device_initialize(void);
extern void ecrobot_device_terminate(void);
extern void user_1ms_isr_type2(void);

#endif
