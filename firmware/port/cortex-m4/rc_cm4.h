/* ringclimb Cortex-M4 port — services of the port for the target images: exit, fault report,
 * stack high-water mark, console text, and instruction counting under `qemu -icount shift=0`. */
#ifndef RC_CM4_H
#define RC_CM4_H

#include <stdbool.h>
#include <stdint.h>

#include "rc_cm4_layout.h"

/* ---- exit and faults (startup.S calls these) */
_Noreturn void rc_cm4_exit(int status);
_Noreturn void rc_cm4_fault(const uint32_t *frame, uint32_t ipsr);

/* ---- console (semihosting stdout) */
void rc_cm4_puts(const char *s);

/* Split a semihosting command line "prog IN OUT" in place; missing arguments keep the values
 * *in and *out had. */
void rc_cm4_parse_args(char *cmd, const char **in, const char **out);

/* ---- stack: size of the region and its high-water mark (bytes below __stack_top whose paint
 * was overwritten since reset).  A frame that reserves stack but never writes its lowest words is
 * not seen: the mark is what was written, not what was reserved. */
uint32_t rc_cm4_stack_size(void);
uint32_t rc_cm4_stack_used(void);

/* ---- instruction counting.  Only meaningful with `-icount shift=0` (1 ns per instruction). */
typedef struct {
    uint32_t turns;      /* turns of the spin loop */
    uint32_t v_edge;     /* counter value that ended the spin */
    uint32_t vernier[4]; /* the four back-to-back reads */
} rc_cm4_clock_raw_t;

/* Start SysTick free-running from the processor clock (no interrupt). */
void rc_cm4_clock_init(void);
/* Take a raw time stamp (assembly, rc_cm4_clock.S). */
void rc_cm4_clock_sample(rc_cm4_clock_raw_t *raw);
/* A loop of exactly 2 n + 1 instructions, n >= 1 (assembly). */
void rc_cm4_spin(uint32_t n);
/* Instructions from the end of `start`'s sample to the start of `stop`'s, minus the calibrated
 * cost of an empty measurement; false when a stamp is inconsistent (no -icount, or the counter
 * misbehaved), *out = 0 then. */
bool rc_cm4_clock_elapsed(const rc_cm4_clock_raw_t *start, const rc_cm4_clock_raw_t *stop,
                          uint32_t *out);
/* Calibrate the empty measurement (call once after rc_cm4_clock_init); returns the raw constant
 * subtracted by rc_cm4_clock_elapsed, or UINT32_MAX when repeated empty measurements disagree. */
uint32_t rc_cm4_clock_calibrate(void);
/* Number of inconsistent stamps seen by rc_cm4_clock_elapsed since reset. */
uint32_t rc_cm4_clock_errors(void);

#endif
