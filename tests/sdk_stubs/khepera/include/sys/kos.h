/* Stand-in for the K-Team Khepera BIOS/KOS header <sys/kos.h> (see ../../../README.md): the
 * types and calls of K-Team's Khepera BIOS manual and examples that the glue uses. */
#ifndef __KOS__
#define __KOS__

typedef signed char int8;
typedef unsigned char uint8;
typedef short int16;
typedef unsigned short uint16;
typedef long int32;
typedef unsigned long uint32;

/* the BIOS sensor table; oProximitySensor[k] is IR sensor k, 10 bits (0..1023) */
typedef struct {
	uint32 oProximitySensor[8];
} IRSENSOR;

extern void sens_reset(void);
extern IRSENSOR *sens_get_pointer(void);
extern void mot_reset(void);
/* wheel speeds in pulses per 10 ms (1 pulse = 0.08 mm) */
extern int32 mot_new_speed_2m(int32 speed_left, int32 speed_right);
extern void mot_stop(void);
/* the system tick counter (1 ms ticks) and suspending the calling task for ms milliseconds */
extern uint32 tim_get_ticcount(void);
extern void tim_suspend_task(uint32 ms);

#endif
