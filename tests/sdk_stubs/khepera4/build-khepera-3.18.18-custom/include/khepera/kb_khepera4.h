/* Stand-in for libkhepera 2.x kb_khepera4.h (K-Team; see ../../../README.md). The sensor and
 * motor calls return <0 on error, >=0 on success. */
#ifndef __khepera4__
#define __khepera4__

#include "knet.h"

#define KH4_SPEED_TO_MM_S 0.6781
#define KH4_MAX_IR_VALUE  1024

enum kh4RegType {
	kh4RegIdle         = 0,
	kh4RegSpeed        = 1,
	kh4RegSpeedProfile = 2,
	kh4RegPosition     = 3,
	kh4RegSOpenLoop    = 4
};

extern int kh4_init(int argc, char *argv[]);
extern int kh4_SetMode(int, knet_dev_t *);
extern int kh4_set_speed(int, int, knet_dev_t *);
extern int kh4_proximity_ir(char *, knet_dev_t *);
extern int kh4_ambiant_ir(char *, knet_dev_t *);

#endif
