/* Stand-in for ev3dev-c source/ev3/ev3.h (in4lio/ev3dev-c, see ../../../README.md).
 * ev3dev-c reads and writes the brick's sysfs when compiled for the brick (__ARM_ARCH_4T__
 * defined) and talks to it over UDP otherwise; the client's variables exist only then. */
#ifndef EV3_H
#define EV3_H

#include <stddef.h>
#include <stdint.h>
#include <stdbool.h>

#ifndef __ARM_ARCH_4T__
extern char *ev3_brick_addr;
extern uint16_t ev3_brick_port;
#endif

typedef uint8_t byte;
typedef uint32_t dword;

typedef uint8_t INX_T;
typedef uint8_t FLAGS_T;

#define DESC_LIMIT   64
#define DESC_VEC_LEN 4

extern int ev3_init(void);
extern void ev3_uninit(void);

#endif
