/* ringclimb Cortex-M4 port — constants shared by the assembly (startup.S, rc_cm4_clock.S) and C.
 * Plain #defines only: this header is included by the assembler too. */
#ifndef RC_CM4_LAYOUT_H
#define RC_CM4_LAYOUT_H

/* Every word of the stack region holds this at reset; rc_cm4_stack_used() finds the lowest word
 * that no longer does. */
#define RC_CM4_STACK_PAINT 0xA5C35AA5

/* SysTick (ARMv7-M system timer) registers. */
#define RC_CM4_SYST_CSR 0xE000E010
#define RC_CM4_SYST_RVR 0xE000E014
#define RC_CM4_SYST_CVR 0xE000E018

/* Exit codes of the images besides the program's own (0 = success). */
#define RC_CM4_EXIT_FAULT 125 /* a fault exception was taken (message on stdout) */

#endif
