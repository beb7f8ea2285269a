# Stand-in for nxtOSEK 3.02 ecrobot/ecrobot.mak (see ../README.md): the variables, include
# folders and rules a program's Makefile gets from it, with nxtOSEK's names. The real one also
# compiles the TOPPERS kernel, the ecrobot and leJOS drivers and writes flash scripts.
ifndef NXTOSEK
    NXTOSEK = /usr/local/src/nxtosek
endif

ECROBOT_ROOT = $(NXTOSEK)/ecrobot
LEJOSNXJSRC_ROOT = $(NXTOSEK)/lejos_nxj/src/
TOPPERS_ROOT = $(NXTOSEK)/toppers_osek
ECROBOT_C_ROOT = $(ECROBOT_ROOT)/c
CXX_ROOT = $(NXTOSEK)/c++

ifndef TOPPERS_OSEK_ROOT_SG
	TOPPERS_OSEK_ROOT_SG = $(TOPPERS_ROOT)
endif

TOPPERS_INC_PATH = \
	$(TOPPERS_ROOT)/kernel \
	$(TOPPERS_ROOT)/com \
	$(TOPPERS_ROOT)/include \
	$(TOPPERS_ROOT)/config/at91sam7s-gnu \
	$(TOPPERS_ROOT)/config/at91sam7s-gnu/lego_nxt \
	$(TOPPERS_ROOT)/sg \
	$(TOPPERS_ROOT)/syslib/at91sam7s-gnu/lego_nxt

TOPPERS_CFG_SOURCE = ./kernel_cfg.c
TOPPERS_CFG_HEADER = ./kernel_id.h

LEJOS_PLATFORM_SOURCES_PATH = nxtvm/platform/nxt
LEJOS_VM_SOURCES_PATH = nxtvm/javavm

C_SOURCES = $(TOPPERS_CFG_SOURCE) $(TARGET_SOURCES)

include $(ECROBOT_ROOT)/tool_gcc.mak

INC_PATH = \
	$(LEJOSNXJSRC_ROOT)/$(LEJOS_PLATFORM_SOURCES_PATH) \
	$(LEJOSNXJSRC_ROOT)/$(LEJOS_VM_SOURCES_PATH) \
	$(ECROBOT_ROOT)/bios \
	$(ECROBOT_ROOT) \
	$(ECROBOT_C_ROOT) \
	$(CXX_ROOT) \
	$(USER_INC_PATH)

RXE_TARGET = $(TARGET)_rxe.elf
RXEBIN_TARGET = $(TARGET).rxe
RXE_LDSCRIPT = $(ECROBOT_ROOT)/ecrobot_rxe.ld

C_OBJECTS = $(addprefix $(O_PATH)/,$(C_SOURCES:.c=.o))

def_target: all

ALL_TARGETS = $(RXE_TARGET) $(RXEBIN_TARGET)

.PHONY: all
all: toppers_cfg $(ALL_TARGETS)

$(RXE_TARGET): $(C_OBJECTS)
	$(LD) -o $@ $(C_OBJECTS) -T $(RXE_LDSCRIPT) $(LDFLAGS)

$(RXEBIN_TARGET): $(RXE_TARGET)
	$(OBJCOPY) -O binary $< $@

.PHONY: toppers_cfg
toppers_cfg:
$(TOPPERS_CFG_SOURCE) $(TOPPERS_CFG_HEADER) implementation.oil : $(TOPPERS_OSEK_OIL_SOURCE)
	$(WINECMD) $(TOPPERS_OSEK_ROOT_SG)/sg/sg.exe $(TOPPERS_OSEK_OIL_SOURCE) \
	-os=ECC2 -I$(TOPPERS_OSEK_ROOT_SG)/sg/impl_oil -template=$(TOPPERS_OSEK_ROOT_SG)/sg/lego_nxt.sgt

.PHONY: clean
clean:
	rm -f $(TOPPERS_CFG_SOURCE) $(TOPPERS_CFG_HEADER) implementation.oil
	rm -rf $(O_PATH)
	rm -f $(ALL_TARGETS)
