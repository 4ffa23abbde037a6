/* ringclimb Cortex-M4 port — the node core image (build/cortex-m4/ringcore.elf).
 *
 * One ring controller: the node core (rc_node: state machine, CAN protocol, parameters, and the
 * kernels it runs) plus its console, with a HAL over semihosting, and the I/O of its sensors, legs
 * and clamp as the HIL simulation's frames (firmware/port/sim/rc_sim_io.c, in the place of a ring
 * board's drivers).  The whole core is linked and --gc-sections keeps only what is referenced, so
 * the image's size is the size of the node core as it stands with that I/O; rc_node_entry_points
 * keeps the entry points a real main loop would call.
 *
 * This image has no CAN bus yet: can_send counts the frames it is handed and drops them, and
 * there is no parameter storage.  Time does not advance (rc_node_step(node, 0) after each chunk
 * of console input), so replies are reproducible.  Runs under QEMU: the console reads the
 * emulator's stdin and answers on its stdout, as the POSIX port's `ringfw --console stdio` does
 * (a test compares the two byte for byte).  At end of input it writes the stack high-water mark
 * and the frame count to stderr and exits 0.
 */
#include "rc_cm4.h"
#include "rc_console.h"
#include "rc_fit.h"
#include "rc_ik.h"
#include "rc_node.h"
#include "rc_pose.h"
#include "rc_semihost.h"
#include "rc_sim_io.h"
#include "rc_text.h"

int main(void);

/* Entry points a node's main loop calls, kept in the image for sizing. */
static const uintptr_t rc_node_entry_points[] = {
    (uintptr_t)&rc_node_init,
    (uintptr_t)&rc_sim_io_init,
    (uintptr_t)&rc_sim_io_rx, /* every received frame: the I/O frames, the rest to rc_node_rx */
    (uintptr_t)&rc_node_step,
    (uintptr_t)&rc_node_command,
    (uintptr_t)&rc_node_load_params,
    (uintptr_t)&rc_pose_step,
    (uintptr_t)&rc_ik,
    (uintptr_t)&rc_fit_circle3,
};

static int32_t rc_stdout = -1;
static uint32_t rc_frames_sent;

static void rc_node_write(void *ctx, const char *data, size_t len)
{
    (void)ctx;
    (void)rc_sh_write(rc_stdout, data, (uint32_t)len);
}

static int rc_hal_can_send(void *ctx, uint32_t id, const uint8_t *data, uint8_t len)
{
    (void)ctx;
    (void)id;
    (void)data;
    (void)len;
    ++rc_frames_sent;
    return 0;
}

static const rc_hal_t rc_hal = {NULL, rc_hal_can_send, NULL};
static rc_node_t rc_node;
static rc_sim_io_t rc_sim;
static const rc_io_port_t rc_io = {&rc_sim, rc_sim_io_out};
static rc_console_t rc_con;
static uint8_t rc_rx[128];

int main(void)
{
    /* the table's address escapes: the compiler and the linker keep it and all it points to */
    const uintptr_t *volatile keep = rc_node_entry_points;
    (void)keep;

    int32_t in = rc_sh_open(":tt", RC_SH_MODE_R);
    rc_stdout = rc_sh_open(":tt", RC_SH_MODE_W);
    if (in < 0 || rc_stdout < 0) {
        return 2;
    }
    if (rc_node_init(&rc_node, 1u, false, &rc_hal, &rc_io) != RC_OK) {
        return 3;
    }
    rc_sim_io_init(&rc_sim, &rc_node);
    rc_console_init(&rc_con, &rc_node, rc_node_write, NULL, "\n");
    for (;;) {
        uint32_t left = rc_sh_read(in, rc_rx, (uint32_t)sizeof rc_rx);
        uint32_t got = (uint32_t)sizeof rc_rx - left;
        if (got == 0u || got > (uint32_t)sizeof rc_rx) {
            break;
        }
        rc_console_feed(&rc_con, rc_rx, got);
        rc_node_step(&rc_node, 0u);
    }
    /* the end-of-run line, built in the console's reply buffer (static: a text buffer in main's
     * frame would be on the stack under every node call and count in the high-water mark) */
    rc_text_t *t = &rc_con.reply;
    rc_text_clear(t);
    rc_text_str(t, "ringcore: stack_used=");
    rc_text_int(t, rc_cm4_stack_used());
    rc_text_str(t, " stack_size=");
    rc_text_int(t, rc_cm4_stack_size());
    rc_text_str(t, " frames_sent=");
    rc_text_int(t, rc_frames_sent);
    rc_text_str(t, "\n");
    int32_t err = rc_sh_open(":tt", 8u); /* "a": the emulator's stderr */
    if (err >= 0) {
        (void)rc_sh_write(err, t->data, (uint32_t)t->len);
    }
    return 0;
}
