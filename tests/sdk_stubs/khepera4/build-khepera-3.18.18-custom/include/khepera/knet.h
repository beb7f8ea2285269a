/* Stand-in for libkhepera 2.x knet.h (K-Team; see ../../../README.md): the device handle and
 * bus names. */
#ifndef __knet__
#define __knet__

typedef struct knet_dev_s knet_dev_t;

#define KNET_BUS_ANY   -1
#define KNET_BUS_I2C    0
#define KNET_BUS_SPI    1
#define KNET_BUS_RS232  2

extern knet_dev_t *knet_open(const char *name, int bus, int argc, char *argv[]);
extern void knet_close(knet_dev_t *dev);

#endif
