/* Stand-in for TOPPERS/OSEK config/at91sam7s-gnu/lego_nxt/sys_defs.h (nxtOSEK; empty there too). */
#ifndef _SYS_DEFS_H_
#define _SYS_DEFS_H_
#endif
