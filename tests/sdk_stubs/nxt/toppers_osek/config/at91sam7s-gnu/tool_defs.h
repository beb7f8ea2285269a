/* Stand-in for TOPPERS/OSEK config/at91sam7s-gnu/tool_defs.h (nxtOSEK): GCC's integer types. */
#ifndef _TOOL_DEFS_H_
#define _TOOL_DEFS_H_

#define _int8_  char
#define _int16_ short
#define _int32_ long
#define _int64_ long long

#ifdef TRUE
#undef TRUE
#endif
#ifdef FALSE
#undef FALSE
#endif

#define Inline static inline

#endif
