# Stand-in for nxtOSEK 3.02 ecrobot/tool_gcc.mak (see ../README.md): the GNU ARM tools and
# the compile rule for $(O_PATH)/%.o, with nxtOSEK's flags.
ifndef COMPILER_PREFIX
COMPILER_PREFIX := arm-none-eabi
endif
ifdef COMPILER_ROOT
CROSS := $(COMPILER_ROOT)/$(COMPILER_PREFIX)-
else
CROSS := $(COMPILER_PREFIX)-
endif

CC      = $(CROSS)gcc
AS      = $(CROSS)as
LD      = $(CROSS)g++ -nostartfiles
OBJCOPY = $(CROSS)objcopy

ifndef WINECMD
WINECMD := wine
endif

ifndef C_OPTIMISATION_FLAGS
C_OPTIMISATION_FLAGS = -Os
endif

CFLAGS = -c -ffreestanding -fsigned-char -mcpu=arm7tdmi $(C_OPTIMISATION_FLAGS) \
	-Winline -Wall -Werror-implicit-function-declaration \
	-mthumb -mthumb-interwork -ffunction-sections -fdata-sections \
	$(addprefix -iquote ,$(INC_PATH)) -I. $(addprefix -I,$(TOPPERS_INC_PATH)) \
	$(addprefix -D,$(ECROBOT_DEF)) $(addprefix -D,$(USER_DEF)) -std=gnu99 $(USER_C_OPT)

LDFLAGS = -mthumb -mthumb-interwork -Wl,--gc-sections --specs=nosys.specs \
	-L$(ECROBOT_ROOT) -lecrobot -lm

$(O_PATH)/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -o $@ $<
