/* Stand-in for TOPPERS/OSEK include/kernel.h (nxtOSEK 3.02; see ../../README.md): the OSEK
 * types, the TASK macro and the services the glue calls. */
#ifndef _KERNEL_H_
#define _KERNEL_H_

#include <sys_defs.h>
#include <cpu_defs.h>
#include <osek.h>

typedef UINT8  TaskType;
typedef UINT8  TaskStateType;
typedef UINT8  ResourceType;
typedef UINT32 EventMaskType;
typedef UINT32 TickType;
typedef UINT8  AlarmType;
typedef UINT8  AppModeType;
typedef UINT8  OSServiceIdType;

typedef TaskType *TaskRefType;

#define DeclareTask(TaskName) extern const TaskType TaskName
#define TASKNAME(TaskName)    TaskMain##TaskName
#define TASK(TaskName)        void TaskMain##TaskName(void)

extern StatusType ActivateTask(TaskType tskid);
extern StatusType TerminateTask(void);
extern StatusType ChainTask(TaskType tskid);
extern StatusType Schedule(void);
extern void StartOS(AppModeType mode);
extern void ShutdownOS(StatusType ercd);

#define OSDEFAULTAPPMODE ((AppModeType) 0x01)

#endif
