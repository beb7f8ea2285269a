/* Stand-in for TOPPERS/OSEK config/at91sam7s-gnu/cpu_defs.h (nxtOSEK). */
#ifndef _CPU_DEFS_H_
#define _CPU_DEFS_H_

#define AT91SAM7S
#define OMIT_ISR1_ENTRY

#endif
