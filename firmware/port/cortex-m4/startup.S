/* ringclimb Cortex-M4 port — vector table and reset handler (mps2-an386, see mps2-an386.ld).
 *
 * Reset: set SP (also when entered at the ELF entry by a loader), copy .data from its load
 * address, zero .bss, paint the whole stack region with RC_CM4_STACK_PAINT, call main(), and hand
 * its return value to rc_cm4_exit (semihosting exit: it becomes QEMU's exit status).
 * The reset handler itself uses no stack, so the painting covers the region completely.
 * Every other exception is a fault for these images: rc_cm4_fault reports it and exits with
 * RC_CM4_EXIT_FAULT.  (A stack overflow runs into unmapped memory below RAM; its exception entry
 * cannot stack either, so the core locks up: QEMU reports "Lockup" and aborts.)
 */
#include "rc_cm4_layout.h"

    .syntax unified
    .cpu cortex-m4
    .thumb

    .section .vectors, "a", %progbits
    .align 2
    .global rc_cm4_vectors
    .type rc_cm4_vectors, %object
rc_cm4_vectors:
    .word __stack_top           /* initial main stack pointer */
    .word rc_cm4_reset          /* Reset */
    .word rc_cm4_fault_entry    /* NMI */
    .word rc_cm4_fault_entry    /* HardFault */
    .word rc_cm4_fault_entry    /* MemManage */
    .word rc_cm4_fault_entry    /* BusFault */
    .word rc_cm4_fault_entry    /* UsageFault */
    .word 0, 0, 0, 0            /* reserved */
    .word rc_cm4_fault_entry    /* SVCall */
    .word rc_cm4_fault_entry    /* DebugMonitor */
    .word 0                     /* reserved */
    .word rc_cm4_fault_entry    /* PendSV */
    .word rc_cm4_fault_entry    /* SysTick (its interrupt is never enabled) */
    /* No entries for external interrupts: these images enable none in the NVIC (all are
     * disabled out of reset), so none can be taken; the code follows the 16 system vectors. */
    .size rc_cm4_vectors, . - rc_cm4_vectors

    .section .text.rc_cm4_reset, "ax", %progbits
    .align 1
    .global rc_cm4_reset
    .thumb_func
    .type rc_cm4_reset, %function
rc_cm4_reset:
    ldr     r0, =__stack_top
    mov     sp, r0
    /* copy .data */
    ldr     r0, =__data_start
    ldr     r1, =__data_end
    ldr     r2, =__data_load
1:  cmp     r0, r1
    bhs     2f
    ldr     r3, [r2], #4
    str     r3, [r0], #4
    b       1b
    /* zero .bss */
2:  ldr     r0, =__bss_start
    ldr     r1, =__bss_end
    movs    r3, #0
3:  cmp     r0, r1
    bhs     4f
    str     r3, [r0], #4
    b       3b
    /* paint the stack */
4:  ldr     r0, =__stack_bottom
    ldr     r1, =__stack_top
    ldr     r3, =RC_CM4_STACK_PAINT
5:  cmp     r0, r1
    bhs     6f
    str     r3, [r0], #4
    b       5b
6:  bl      main
    bl      rc_cm4_exit         /* r0 = main's return value; does not return */
7:  b       7b
    .size rc_cm4_reset, . - rc_cm4_reset

    .section .text.rc_cm4_fault_entry, "ax", %progbits
    .align 1
    .global rc_cm4_fault_entry
    .thumb_func
    .type rc_cm4_fault_entry, %function
rc_cm4_fault_entry:
    tst     lr, #4
    ite     eq
    mrseq   r0, msp
    mrsne   r0, psp
    mrs     r1, ipsr
    bl      rc_cm4_fault        /* (exception frame, IPSR); does not return */
8:  b       8b
    .size rc_cm4_fault_entry, . - rc_cm4_fault_entry

    .ltorg
