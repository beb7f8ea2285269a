/* Stand-in for TOPPERS/OSEK include/osek.h (nxtOSEK): the basic types and E_OK. */
#ifndef _OSEK_H_
#define _OSEK_H_

#include <t_stddef.h>

typedef int BOOL;
typedef signed _int8_    INT8;
typedef unsigned _int8_  UINT8;
typedef signed _int16_   INT16;
typedef unsigned _int16_ UINT16;
typedef signed _int32_   INT32;
typedef unsigned _int32_ UINT32;

typedef UINT8 StatusType;
#define E_OK ((StatusType) 0)

#define TRUE  ((BOOL) 1)
#define FALSE ((BOOL) 0)

#endif
