/* Fake libkhepera for the host build of the khepera4 glue (see fake_common.h);
 * kh4_proximity_ir fails (-1, buffer filled with 0xff) on the steps in FAKE_FAIL. */
#include "fake_common.h"
#include "linux_clock.h"

struct knet_dev_s { int id; };
static struct knet_dev_s dspic;

int kh4_init(int argc, char *argv[]) { (void)argc; (void)argv; return 0; }
struct knet_dev_s *knet_open(const char *name, int bus, int argc, char *argv[])
{
    (void)name; (void)bus; (void)argc; (void)argv;
    return &dspic;
}
void knet_close(struct knet_dev_s *d) { (void)d; }
int kh4_SetMode(int mode, struct knet_dev_s *d) { (void)d; printf("kh4_SetMode %d\n", mode); return 0; }
int kh4_set_speed(int l, int r, struct knet_dev_s *d) { (void)d; printf("kh4_set_speed %d %d\n", l, r); fake_work(); fake_work(); return 0; }

int kh4_proximity_ir(char *buf, struct knet_dev_s *d)
{
    int k;
    long v = fake_reading();
    (void)d;
    if (fake_fails(fake_step)) {
        memset(buf, 0xff, 24);
        return -1;
    }
    for (k = 0; k < 12; k++) {
        buf[2 * k] = (char)(v & 0xff);
        buf[2 * k + 1] = (char)((v >> 8) & 0xff);
    }
    return 24;
}
