/* Stand-in for ev3dev-c source/ev3/ev3_tacho.h: the tacho "command" identifiers and the calls
 * the glue uses. */
#ifndef EV3_TACHO_H
#define EV3_TACHO_H

#include "ev3.h"

enum {
	TACHO_COMMAND__NONE_ = 0,
	TACHO_RUN_FOREVER,
	TACHO_RUN_TO_ABS_POS,
	TACHO_RUN_TO_REL_POS,
	TACHO_RUN_TIMED,
	TACHO_RUN_DIRECT,
	TACHO_STOP,
	TACHO_RESET,
	TACHO_COMMAND__COUNT_,
	TACHO_COMMAND__UNKNOWN_ = TACHO_COMMAND__COUNT_
};

extern size_t get_tacho_max_speed(uint8_t sn, int *buf);
extern size_t set_tacho_speed_sp(uint8_t sn, int value);
extern bool ev3_search_tacho_plugged_in(uint8_t port, uint8_t extport, uint8_t *sn, uint8_t from);
extern size_t set_tacho_command_inx(uint8_t sn, INX_T command_inx);
extern int ev3_tacho_init(void);

#endif
