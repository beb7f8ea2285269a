/* Stand-in for brickOS include/sys/bitops.h (nothing of it is used by the glue). */
#ifndef __sys_bitops_h__
#define __sys_bitops_h__
#endif
