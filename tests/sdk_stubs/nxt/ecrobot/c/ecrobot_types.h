/* Stand-in for nxtOSEK ecrobot/c/ecrobot_types.h. */
#ifndef _ECROBOT_TYPES_H_
#define _ECROBOT_TYPES_H_

#include "mytypes.h"

typedef          char CHAR;
typedef unsigned  int UINT;
typedef   signed  int SINT;
typedef         float F32;
typedef        double F64;

#endif
