/* Stand-in for ev3dev-c source/ev3/ev3_sensor.h. The mode identifiers are entries of one long
 * enum in ev3dev-c (every driver's modes in turn); the two the glue uses have their values
 * there written out. get_sensor_value returns the count of bytes read, 0 on failure. */
#ifndef EV3_SENSOR_H
#define EV3_SENSOR_H

#include "ev3.h"

enum {
	SENSOR_MODE__NONE_ = 0,
	LEGO_EV3_COLOR_COL_REFLECT = 88,
	LEGO_EV3_COLOR_COL_AMBIENT = 89, COLOR_COL_AMBIENT = LEGO_EV3_COLOR_COL_AMBIENT,
	LEGO_EV3_IR_IR_PROX = 95, IR_IR_PROX = LEGO_EV3_IR_IR_PROX
};

extern size_t get_sensor_value(uint8_t inx, uint8_t sn, int *buf);
extern bool ev3_search_sensor_plugged_in(uint8_t port, uint8_t extport, uint8_t *sn, uint8_t from);
extern size_t set_sensor_mode_inx(uint8_t sn, INX_T mode_inx);
extern int ev3_sensor_init(void);

#endif
