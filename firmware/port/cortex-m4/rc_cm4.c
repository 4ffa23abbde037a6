/* ringclimb Cortex-M4 port — port services (see rc_cm4.h). */
#include "rc_cm4.h"

#include "rc_semihost.h"
#include "rc_text.h"

extern uint32_t __stack_bottom[];
extern uint32_t __stack_top[];

/* ---------------------------------------------------------------- exit, faults, console */

_Noreturn void rc_cm4_exit(int status)
{
    rc_sh_exit((uint32_t)status);
}

void rc_cm4_puts(const char *s)
{
    rc_sh_write0(s);
}

#define RC_SCB_CFSR (*(volatile const uint32_t *)0xE000ED28u)
#define RC_SCB_HFSR (*(volatile const uint32_t *)0xE000ED2Cu)
#define RC_SCB_MMFAR (*(volatile const uint32_t *)0xE000ED34u)
#define RC_SCB_BFAR (*(volatile const uint32_t *)0xE000ED38u)

static void rc_cm4_hex_field(rc_text_t *t, const char *name, uint32_t v)
{
    rc_text_str(t, name);
    rc_text_str(t, "=0x");
    rc_text_hex(t, v, 8u);
}

_Noreturn void rc_cm4_fault(const uint32_t *frame, uint32_t ipsr)
{
    rc_text_t t;
    rc_text_clear(&t);
    rc_text_str(&t, "\nrc_cm4: FAULT exception=");
    rc_text_int(&t, (int64_t)(ipsr & 0x1FFu));
    rc_cm4_hex_field(&t, " pc", frame[6]);
    rc_cm4_hex_field(&t, " lr", frame[5]);
    rc_cm4_hex_field(&t, " cfsr", RC_SCB_CFSR);
    rc_cm4_hex_field(&t, " hfsr", RC_SCB_HFSR);
    rc_cm4_hex_field(&t, " mmfar", RC_SCB_MMFAR);
    rc_cm4_hex_field(&t, " bfar", RC_SCB_BFAR);
    rc_text_str(&t, "\n");
    rc_sh_write0(t.data);
    rc_sh_exit(RC_CM4_EXIT_FAULT);
}

/* ---------------------------------------------------------------- stack */

uint32_t rc_cm4_stack_size(void)
{
    return (uint32_t)((uintptr_t)__stack_top - (uintptr_t)__stack_bottom);
}

uint32_t rc_cm4_stack_used(void)
{
    const volatile uint32_t *p = __stack_bottom;
    const volatile uint32_t *top = __stack_top;
    while (p < top && *p == (uint32_t)RC_CM4_STACK_PAINT) {
        ++p;
    }
    return (uint32_t)((uintptr_t)top - (uintptr_t)p);
}

/* ---------------------------------------------------------------- instruction counting */

#define RC_SYST_CSR (*(volatile uint32_t *)RC_CM4_SYST_CSR)
#define RC_SYST_RVR (*(volatile uint32_t *)RC_CM4_SYST_RVR)
#define RC_SYST_CVR (*(volatile uint32_t *)RC_CM4_SYST_CVR)

#define RC_COUNTER_MASK 0x00FFFFFFu
#define RC_INSN_PER_TICK 40u                             /* 25 MHz SysTick at 1 ns/instruction */
#define RC_CLOCK_PERIOD (RC_INSN_PER_TICK << 24)         /* instructions per counter wrap */
#define RC_CALIBRATION_RUNS 16

static uint32_t rc_clock_offset;
static uint32_t rc_clock_error_count;

void rc_cm4_clock_init(void)
{
    RC_SYST_CSR = 0u;
    RC_SYST_RVR = RC_COUNTER_MASK;
    RC_SYST_CVR = 0u;
    RC_SYST_CSR = 0x5u; /* ENABLE | CLKSOURCE = processor clock, no interrupt */
    rc_clock_offset = 0u;
}

static uint32_t rc_mod_sub(uint32_t a, uint32_t b)
{
    return a >= b ? a - b : a + (RC_CLOCK_PERIOD - b);
}

/* Time (mod RC_CLOCK_PERIOD, up to a constant) of the sample's exit, from the vernier.
 * rc_cm4_clock.S: the detecting read is at t_d; the vernier reads at t_d + 37 + k; the first that
 * sees the next value is exactly one tick (40 instructions) after the first instruction that saw
 * v_edge, so t_d = T_edge + 3 - k, and the exit is a fixed number of instructions after t_d. */
static bool rc_clock_exit_time(const rc_cm4_clock_raw_t *raw, uint32_t *t)
{
    uint32_t v = raw->v_edge & RC_COUNTER_MASK;
    uint32_t next = (v - 1u) & RC_COUNTER_MASK;
    int first = -1;
    for (int k = 0; k < 4; ++k) {
        uint32_t r = raw->vernier[k] & RC_COUNTER_MASK;
        if (r == next) {
            if (first < 0) {
                first = k;
            }
        } else if (r != v || first >= 0) {
            return false;
        }
    }
    if (first < 0 || raw->turns == 0u || raw->turns > 64u) {
        return false;
    }
    uint32_t elapsed_ticks = RC_COUNTER_MASK - v;
    *t = rc_mod_sub(RC_INSN_PER_TICK * elapsed_ticks, (uint32_t)first);
    return true;
}

/* Time of the sample's entry: the spin loop took 4 instructions a turn. */
static bool rc_clock_entry_time(const rc_cm4_clock_raw_t *raw, uint32_t *t)
{
    uint32_t exit_t;
    if (!rc_clock_exit_time(raw, &exit_t)) {
        return false;
    }
    *t = rc_mod_sub(exit_t, 4u * raw->turns);
    return true;
}

static bool rc_clock_raw_elapsed(const rc_cm4_clock_raw_t *start, const rc_cm4_clock_raw_t *stop,
                                 uint32_t *out)
{
    uint32_t t0;
    uint32_t t1;
    if (!rc_clock_exit_time(start, &t0) || !rc_clock_entry_time(stop, &t1)) {
        return false;
    }
    *out = rc_mod_sub(t1, t0);
    return true;
}

bool rc_cm4_clock_elapsed(const rc_cm4_clock_raw_t *start, const rc_cm4_clock_raw_t *stop,
                          uint32_t *out)
{
    uint32_t raw;
    if (!rc_clock_raw_elapsed(start, stop, &raw) || raw < rc_clock_offset) {
        ++rc_clock_error_count;
        *out = 0u;
        return false;
    }
    *out = raw - rc_clock_offset;
    return true;
}

uint32_t rc_cm4_clock_calibrate(void)
{
    static rc_cm4_clock_raw_t a;
    static rc_cm4_clock_raw_t b;
    uint32_t first = UINT32_MAX;
    for (int i = 0; i < RC_CALIBRATION_RUNS; ++i) {
        rc_cm4_clock_sample(&a);
        rc_cm4_clock_sample(&b);
        uint32_t raw;
        if (!rc_clock_raw_elapsed(&a, &b, &raw) || (i > 0 && raw != first)) {
            rc_clock_offset = 0u;
            return UINT32_MAX;
        }
        first = raw;
    }
    rc_clock_offset = first;
    return first;
}

uint32_t rc_cm4_clock_errors(void)
{
    return rc_clock_error_count;
}

/* Split the command line "prog IN OUT" in place; missing arguments keep the defaults. */
void rc_cm4_parse_args(char *cmd, const char **in, const char **out)
{
    char *argv[3] = {NULL, NULL, NULL};
    int argc = 0;
    char *p = cmd;
    while (*p != '\0' && argc < 3) {
        while (*p == ' ') {
            *p++ = '\0';
        }
        if (*p == '\0') {
            break;
        }
        argv[argc++] = p;
        while (*p != '\0' && *p != ' ') {
            ++p;
        }
    }
    if (argc >= 2) {
        *in = argv[1];
    }
    if (argc >= 3) {
        *out = argv[2];
    }
}
