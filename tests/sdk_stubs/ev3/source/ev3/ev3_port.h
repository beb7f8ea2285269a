/* Stand-in for ev3dev-c source/ev3/ev3_port.h: port identifiers (the port's character). */
#ifndef EV3_PORT_H
#define EV3_PORT_H

#include "ev3.h"

#define EV3_PORT__NONE_ 0
#define EXT_PORT__NONE_ EV3_PORT__NONE_

#define INPUT_1 49
#define INPUT_2 50
#define INPUT_3 51
#define INPUT_4 52

#define OUTPUT_A 65
#define OUTPUT_B 66
#define OUTPUT_C 67
#define OUTPUT_D 68

extern int ev3_port_init(void);

#endif
