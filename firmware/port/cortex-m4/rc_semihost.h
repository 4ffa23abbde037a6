/* ringclimb Cortex-M4 port — ARM semihosting (the "bkpt 0xAB" interface of the ARM semihosting
 * specification), as served by QEMU with `-semihosting-config enable=on,target=native`.
 *
 * Only the calls the images use.  Handles are the host's; ":tt" opened for reading is the
 * emulator's stdin, for writing its stdout.  Reads and writes return the number of bytes NOT
 * transferred (0: all of them), as the specification does.
 */
#ifndef RC_SEMIHOST_H
#define RC_SEMIHOST_H

#include <stdint.h>

/* SYS_OPEN modes (ISO C fopen equivalents). */
#define RC_SH_MODE_R 0u   /* "r"  */
#define RC_SH_MODE_RB 1u  /* "rb" */
#define RC_SH_MODE_W 4u   /* "w"  */
#define RC_SH_MODE_WB 5u  /* "wb" */

int32_t rc_sh_open(const char *path, uint32_t mode);  /* handle, or -1 */
int32_t rc_sh_close(int32_t handle);                  /* 0 or -1 */
uint32_t rc_sh_write(int32_t handle, const void *data, uint32_t len);
uint32_t rc_sh_read(int32_t handle, void *data, uint32_t len);
void rc_sh_write0(const char *s);                     /* NUL-terminated string to the console */
void rc_sh_writec(char c);
int32_t rc_sh_readc(void);                            /* one byte from the console (blocks) */
/* The command line given to the emulator (QEMU: the `arg=` items of -semihosting-config, space
 * separated, the first being the program name by convention).  Returns 0, or -1 if it does not fit
 * (buf gets "" then). */
int32_t rc_sh_get_cmdline(char *buf, uint32_t cap);
/* Stop the emulator with this exit status (SYS_EXIT_EXTENDED; falls back to SYS_EXIT, which can
 * only tell success from failure). */
_Noreturn void rc_sh_exit(uint32_t status);

#endif
