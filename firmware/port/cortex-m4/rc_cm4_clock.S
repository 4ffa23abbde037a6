/* ringclimb Cortex-M4 port — instruction-exact time stamps from SysTick under `qemu -icount`.
 *
 * With `-icount shift=0` QEMU advances virtual time by exactly 1 ns per guest instruction, and the
 * mps2-an386 SysTick (CLKSOURCE = processor clock) counts at 25 MHz: one count per 40
 * instructions.  rc_cm4_clock_sample pins a time stamp to the instruction:
 *   1. spin reading SYST_CVR (4 instructions a turn) until the value changes: the change happened
 *      within the last 4 instructions;
 *   2. wait a fixed 34 instructions, so that the next change falls inside a window of 4
 *      back-to-back single-instruction reads (the vernier);
 *   3. the first of the 4 reads that sees the next value gives the phase exactly.
 * rc_cm4_clock.c turns the raw record into entry and exit times (see rc_cm4.h).  Every instruction
 * below counts: do not edit without re-deriving the offsets in rc_cm4_clock.c.
 */
#include "rc_cm4_layout.h"

    .syntax unified
    .cpu cortex-m4
    .thumb

    .section .text.rc_cm4_clock_sample, "ax", %progbits
    .align 2
    .global rc_cm4_clock_sample
    .thumb_func
    .type rc_cm4_clock_sample, %function
rc_cm4_clock_sample:            /* r0 = rc_cm4_clock_raw_t * */
    push    {r4-r7}             /* entry + 0 */
    ldr     r1, =RC_CM4_SYST_CVR
    movs    r3, #0              /* r3 = turns of the spin loop */
    ldr     r2, [r1]            /* entry + 3: reference value */
1:  adds    r3, r3, #1          /* turn j: entry + 4j */
    ldr     r4, [r1]            /* turn j: entry + 4j + 1  (t_d for the last turn) */
    cmp     r4, r2
    beq     1b
    .rept 34
    nop                         /* t_d + 3 .. t_d + 36 */
    .endr
    ldr     r5, [r1]            /* t_d + 37 */
    ldr     r6, [r1]            /* t_d + 38 */
    ldr     r7, [r1]            /* t_d + 39 */
    ldr     r12, [r1]           /* t_d + 40 */
    stmia   r0, {r3-r7, r12}    /* turns, v_d, vernier[0..3] */
    pop     {r4-r7}
    bx      lr
    .size rc_cm4_clock_sample, . - rc_cm4_clock_sample
    .ltorg

/* A loop of exactly 2 n + 1 instructions (n >= 1) for checking the counts: subs/bne n times, bx. */
    .section .text.rc_cm4_spin, "ax", %progbits
    .align 2
    .global rc_cm4_spin
    .thumb_func
    .type rc_cm4_spin, %function
rc_cm4_spin:                    /* r0 = n >= 1 */
2:  subs    r0, r0, #1
    bne     2b
    bx      lr
    .size rc_cm4_spin, . - rc_cm4_spin
