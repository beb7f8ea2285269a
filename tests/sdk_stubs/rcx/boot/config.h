/* Stand-in for brickOS 0.9.0 boot/config.h (see ../../README.md): the kernel options the
 * headers test, as the default kernel sets them. */
#ifndef __config_h__
#define __config_h__

#define CONF_TIME
#define CONF_MM
#define CONF_TM
#define CONF_AUTOSHUTOFF
#define CONF_SETJMP
#define CONF_ATOMIC
#define CONF_SEMAPHORES
#define CONF_CRITICAL_SECTIONS
#define CONF_PROGRAM
#define CONF_VIS
#define CONF_LNP
#define CONF_DKEY
#define CONF_CONIO
#define CONF_ASCII
#define CONF_DSOUND
#define CONF_DMOTOR
#define CONF_DSENSOR
#define CONF_DSENSOR_ROTATION

#endif
