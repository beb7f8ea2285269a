/* Stand-in for brickOS include/mem.h: its size_t. */
#ifndef __mem_h__
#define __mem_h__

typedef unsigned size_t;

#endif
