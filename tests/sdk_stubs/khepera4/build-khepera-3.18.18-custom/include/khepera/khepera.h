/* Stand-in for libkhepera 2.x khepera.h (K-Team), the header programs include as
 * <khepera/khepera.h>; it gathers the library's headers. */
#ifndef __khepera__
#define __khepera__

#include "knet.h"
#include "kb_khepera4.h"

#endif
