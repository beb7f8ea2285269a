/* Stand-in for TOPPERS/OSEK include/t_stddef.h (nxtOSEK). */
#ifndef _T_STDDEF_H_
#define _T_STDDEF_H_

#include <tool_defs.h>

#endif
