/* ringclimb Cortex-M4 port — semihosting calls (see rc_semihost.h). */
#include "rc_semihost.h"

#include <stddef.h>

#define SYS_OPEN 0x01u
#define SYS_CLOSE 0x02u
#define SYS_WRITEC 0x03u
#define SYS_WRITE0 0x04u
#define SYS_WRITE 0x05u
#define SYS_READ 0x06u
#define SYS_READC 0x07u
#define SYS_GET_CMDLINE 0x15u
#define SYS_EXIT 0x18u
#define SYS_EXIT_EXTENDED 0x20u

#define ADP_STOPPED_APPLICATION_EXIT 0x20026u
#define ADP_STOPPED_RUNTIME_ERROR 0x20023u

static int32_t rc_sh_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return (int32_t)r0;
}

static uint32_t rc_strlen(const char *s)
{
    uint32_t n = 0;
    while (s[n] != '\0') {
        ++n;
    }
    return n;
}

int32_t rc_sh_open(const char *path, uint32_t mode)
{
    const uint32_t block[3] = {(uint32_t)(uintptr_t)path, mode, rc_strlen(path)};
    return rc_sh_call(SYS_OPEN, block);
}

int32_t rc_sh_close(int32_t handle)
{
    const uint32_t block[1] = {(uint32_t)handle};
    return rc_sh_call(SYS_CLOSE, block);
}

uint32_t rc_sh_write(int32_t handle, const void *data, uint32_t len)
{
    const uint32_t block[3] = {(uint32_t)handle, (uint32_t)(uintptr_t)data, len};
    return (uint32_t)rc_sh_call(SYS_WRITE, block);
}

uint32_t rc_sh_read(int32_t handle, void *data, uint32_t len)
{
    const uint32_t block[3] = {(uint32_t)handle, (uint32_t)(uintptr_t)data, len};
    return (uint32_t)rc_sh_call(SYS_READ, block);
}

void rc_sh_write0(const char *s)
{
    (void)rc_sh_call(SYS_WRITE0, s);
}

void rc_sh_writec(char c)
{
    (void)rc_sh_call(SYS_WRITEC, &c);
}

int32_t rc_sh_readc(void)
{
    return rc_sh_call(SYS_READC, NULL);
}

int32_t rc_sh_get_cmdline(char *buf, uint32_t cap)
{
    uint32_t block[2] = {(uint32_t)(uintptr_t)buf, cap};
    if (cap == 0u) {
        return -1;
    }
    int32_t rc = rc_sh_call(SYS_GET_CMDLINE, block);
    if (rc != 0) {
        buf[0] = '\0';
        return -1;
    }
    return 0;
}

_Noreturn void rc_sh_exit(uint32_t status)
{
    const uint32_t block[2] = {ADP_STOPPED_APPLICATION_EXIT, status};
    (void)rc_sh_call(SYS_EXIT_EXTENDED, block);
    /* not supported by this host: plain SYS_EXIT only tells success from failure */
    (void)rc_sh_call(SYS_EXIT, (const void *)(uintptr_t)(status == 0u ? ADP_STOPPED_APPLICATION_EXIT
                                                                       : ADP_STOPPED_RUNTIME_ERROR));
    for (;;) {
    }
}
