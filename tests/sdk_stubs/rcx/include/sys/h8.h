/* Stand-in for brickOS include/sys/h8.h: the A/D result registers the sensor macros name. */
#ifndef __sys_h8_h__
#define __sys_h8_h__

extern volatile unsigned AD_A;
extern volatile unsigned AD_B;
extern volatile unsigned AD_C;
extern volatile unsigned AD_D;
extern volatile unsigned char PORT6;

#endif
