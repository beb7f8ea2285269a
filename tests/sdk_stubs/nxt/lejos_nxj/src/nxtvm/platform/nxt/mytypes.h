/* Stand-in for nxtOSEK lejos_nxj/src/nxtvm/platform/nxt/mytypes.h (see ../../../../../../README.md). */
#ifndef __MTYPES_H__
#  define __MTYPES_H__

typedef unsigned char U8;
typedef signed char S8;
typedef unsigned short U16;
typedef signed short S16;
typedef unsigned long U32;
typedef signed long S32;

#endif
