/* ringclimb Cortex-M4 port — the replay image (build/cortex-m4/replay.elf).
 *
 * Replays the CAN frames one node received in a recorded HIL run through the node core, exactly
 * as the POSIX port drives it in a lock-step run (`ringfw --node N --clock sim --can ...`):
 * rc_node_init(node, N, sim_clock = true, hal, io) with the default parameters (a simulation sets
 * its parameters over the bus, and those ParamRequest frames are in the stream) and the
 * simulation's I/O frames as the node's I/O (firmware/port/sim/rc_sim_io.h), then rc_sim_io_rx
 * for every received frame in order (the I/O frames and SimTick to the node's inputs and control
 * step, the rest to rc_node_rx).  In that mode the POSIX port never calls rc_node_step (time
 * comes from SimTick), keeps no parameter file (params_store succeeds without storing) and its
 * console receives nothing, so the frames are the node's only input.  The HAL's can_send collects
 * the frames the node sends; they are written per tick for the host to compare with the
 * recording.
 *
 * Run (semihosting, see README.md):  qemu-system-arm ... -semihosting-config
 *   enable=on,target=native,arg=replay.elf,arg=IN,arg=OUT -kernel replay.elf
 * optionally with `-icount shift=0,sleep=off` for instruction counts (input flag bit 0).
 *
 * Formats: little-endian 32-bit words (hil/replay.py writes and reads them).
 *   input:  magic "RRP1", version, node id, flags (bit 0: count instructions); then records of 4
 *           words: FRAME (word0 = 1 | len << 8, CAN id, data bytes 0-3, data bytes 4-7),
 *           TICK (word0 = 2, tick number, 0, 0): the end of a tick's frames, END (word0 = 0).
 *   output: magic "RRO1", version, node id, flags; per TICK of the input a record of 8 words
 *           (2, tick, frames sent, instructions of all rc_sim_io_rx calls of the tick, of those
 *           the SimTick ones (the control step), tick flags, node interval, node state) followed
 *           by the frames sent, 4 words each (CAN id, len, data bytes 0-3, data bytes 4-7); at the
 *           end a SUMMARY record (15, status, 10, then: ticks, frames received, frames sent,
 *           stack size, stack high-water mark (painted), clock calibration, clock errors,
 *           tx_errors, rx_rejected, 0).
 *   tick flags: bit 0 a control interval ran (the gait started a new interval: centring fit,
 *           pose update and IK), bit 1 a centring fit ran (an ultrasonic frame), bit 2 an
 *           instruction count failed, bit 3 a frame sent was dropped (more than one tick may
 *           hold, or longer than 8 bytes).
 * Exit status: 0, or RC_RP_EXIT_* (arguments, format, I/O); the summary's status says why.
 */
#include "rc_cm4.h"
#include "rc_node.h"
#include "rc_semihost.h"
#include "rc_sim_io.h"
#include "ringclimb.h"

int main(void);

#define RC_RP_MAGIC_IN 0x31505252u  /* "RRP1" */
#define RC_RP_MAGIC_OUT 0x314F5252u /* "RRO1" */
#define RC_RP_VERSION 1u
#define RC_RP_FLAG_MEASURE 0x1u

enum {
    RC_RP_END = 0,
    RC_RP_FRAME = 1,
    RC_RP_TICK = 2,
    RC_RP_SUMMARY = 15,
};

enum {
    RC_RP_TF_INTERVAL = 0x1,
    RC_RP_TF_FIT = 0x2,
    RC_RP_TF_CLOCK_ERROR = 0x4,
    RC_RP_TF_TX_OVERFLOW = 0x8,
};

#define RC_RP_EXIT_ARGS 2
#define RC_RP_EXIT_FORMAT 3
#define RC_RP_EXIT_IO 4

#define RC_RP_CHUNK 64u  /* input records read at a time */
#define RC_RP_TX_MAX 96u /* frames one tick may send */
#define RC_RP_SUMMARY_WORDS 10u

/* ---------------------------------------------------------------- I/O */

static int32_t rc_fin = -1;
static int32_t rc_fout = -1;
static uint32_t rc_in[4u * RC_RP_CHUNK];
static uint32_t rc_in_n;   /* records in rc_in */
static uint32_t rc_in_pos; /* next record */

static bool rc_write_words(const uint32_t *w, uint32_t n)
{
    uint32_t len = 4u * n;
    return len == 0u || rc_sh_write(rc_fout, w, len) == 0u;
}

/* The next input record, or NULL at the end of the file (a partial record is an error). */
static const uint32_t *rc_next_record(bool *io_error)
{
    if (rc_in_pos == rc_in_n) {
        uint32_t want = (uint32_t)sizeof rc_in;
        uint32_t left = rc_sh_read(rc_fin, rc_in, want);
        if (left > want) {
            *io_error = true;
            return NULL;
        }
        uint32_t got = want - left;
        if (got % 16u != 0u) {
            *io_error = true;
            return NULL;
        }
        rc_in_n = got / 16u;
        rc_in_pos = 0;
        if (rc_in_n == 0u) {
            return NULL;
        }
    }
    return &rc_in[4u * rc_in_pos++];
}

/* ---------------------------------------------------------------- the node and its HAL */

static rc_node_t rc_node;
static rc_sim_io_t rc_sim;
static uint32_t rc_tx[RC_RP_TX_MAX * 4u]; /* the current tick's frames, 4 words each */
static uint32_t rc_tx_n;
static uint32_t rc_tx_dropped;

static void rc_unpack4(uint32_t w, uint8_t *d)
{
    for (uint32_t k = 0; k < 4u; ++k) {
        d[k] = (uint8_t)(w >> (8u * k));
    }
}

/* As a CAN driver hands a frame to a transmit mailbox: id, length, the data bytes. */
static int rc_hal_can_send(void *ctx, uint32_t id, const uint8_t *data, uint8_t len)
{
    (void)ctx;
    if (rc_tx_n == RC_RP_TX_MAX || len > 8u) {
        ++rc_tx_dropped;
        return 0; /* reported as a tick flag (the host fails the replay) */
    }
    uint32_t *f = &rc_tx[4u * rc_tx_n++];
    f[0] = id;
    f[1] = len;
    f[2] = 0;
    f[3] = 0;
    uint8_t *d = (uint8_t *)(void *)&f[2];
    for (uint8_t i = 0; i < len; ++i) {
        d[i] = data[i];
    }
    return 0;
}

/* The POSIX port without a parameter file: storing succeeds and keeps nothing. */
static int rc_hal_params_store(void *ctx, const rc_params_t *params)
{
    (void)ctx;
    (void)params;
    return 0;
}

static const rc_hal_t rc_hal = {NULL, rc_hal_can_send, rc_hal_params_store};
static const rc_io_port_t rc_io = {&rc_sim, rc_sim_io_out};

/* ---------------------------------------------------------------- the replay */

static rc_cm4_clock_raw_t rc_t0;
static rc_cm4_clock_raw_t rc_t1;

typedef struct {
    uint32_t ticks;
    uint32_t frames_in;
    uint32_t frames_out;
    uint32_t instr_rx;   /* the current tick: every rc_sim_io_rx */
    uint32_t instr_ctrl; /* the current tick: the SimTick frames' rc_sim_io_rx */
    uint32_t flags;
    uint32_t interval0;
    uint32_t fit_seq0;
} rc_rp_state_t;

static rc_rp_state_t rc_st;
/* headers and the summary are built here, off the stack: the replay's stack high-water mark is
 * the node's (plus this loop's small frames) */
static uint32_t rc_words[3u + RC_RP_SUMMARY_WORDS];

static void rc_rp_tick_start(void)
{
    rc_st.instr_rx = 0;
    rc_st.instr_ctrl = 0;
    rc_st.flags = 0;
    rc_st.interval0 = rc_node.ring.interval;
    rc_st.fit_seq0 = rc_node.ring.fit_seq;
    rc_tx_n = 0;
    rc_tx_dropped = 0;
}

static void rc_rp_frame(const uint32_t *rec, bool measure)
{
    static uint8_t data[8];
    uint8_t len = (uint8_t)((rec[0] >> 8) & 0xFFu);
    uint32_t id = rec[1];
    rc_unpack4(rec[2], data);
    rc_unpack4(rec[3], &data[4]);
    ++rc_st.frames_in;
    if (!measure) {
        rc_sim_io_rx(&rc_sim, id, data, len);
        return;
    }
    uint32_t count = 0;
    rc_cm4_clock_sample(&rc_t0);
    rc_sim_io_rx(&rc_sim, id, data, len);
    rc_cm4_clock_sample(&rc_t1);
    if (!rc_cm4_clock_elapsed(&rc_t0, &rc_t1, &count)) {
        rc_st.flags |= RC_RP_TF_CLOCK_ERROR;
    }
    rc_st.instr_rx += count;
    if (id == RINGCLIMB_SIM_TICK_FRAME_ID) {
        rc_st.instr_ctrl += count;
    }
}

static bool rc_rp_tick_end(uint32_t tick)
{
    if (rc_node.ring.interval != rc_st.interval0) {
        rc_st.flags |= RC_RP_TF_INTERVAL;
    }
    if (rc_node.ring.fit_seq != rc_st.fit_seq0) {
        rc_st.flags |= RC_RP_TF_FIT;
    }
    if (rc_tx_dropped != 0u) {
        rc_st.flags |= RC_RP_TF_TX_OVERFLOW;
    }
    uint32_t *head = rc_words;
    head[0] = RC_RP_TICK;
    head[1] = tick;
    head[2] = rc_tx_n;
    head[3] = rc_st.instr_rx;
    head[4] = rc_st.instr_ctrl;
    head[5] = rc_st.flags;
    head[6] = rc_node.ring.interval;
    head[7] = (uint32_t)rc_node.state;
    ++rc_st.ticks;
    rc_st.frames_out += rc_tx_n;
    bool ok = rc_write_words(head, 8u) && rc_write_words(rc_tx, 4u * rc_tx_n);
    rc_rp_tick_start();
    return ok;
}

static int rc_rp_run(bool measure)
{
    bool io_error = false;
    rc_rp_tick_start();
    for (;;) {
        const uint32_t *rec = rc_next_record(&io_error);
        if (rec == NULL) {
            return io_error ? RC_RP_EXIT_IO : RC_RP_EXIT_FORMAT; /* no END record */
        }
        uint32_t kind = rec[0] & 0xFFu;
        if (kind == RC_RP_END) {
            return 0;
        }
        if (kind == RC_RP_FRAME) {
            if (((rec[0] >> 8) & 0xFFu) > 8u || rec[1] > 0x7FFu) {
                return RC_RP_EXIT_FORMAT; /* not a classic CAN frame with an 11-bit id */
            }
            rc_rp_frame(rec, measure);
        } else if (kind == RC_RP_TICK) {
            if (!rc_rp_tick_end(rec[1])) {
                return RC_RP_EXIT_IO;
            }
        } else {
            return RC_RP_EXIT_FORMAT;
        }
    }
}

int main(void)
{
    static char cmd[256];
    const char *in_path = "replay_in.bin";
    const char *out_path = "replay_out.bin";
    if (rc_sh_get_cmdline(cmd, (uint32_t)sizeof cmd) == 0) {
        rc_cm4_parse_args(cmd, &in_path, &out_path);
    }
    rc_cm4_clock_init();
    uint32_t offset = rc_cm4_clock_calibrate();
    rc_fin = rc_sh_open(in_path, RC_SH_MODE_RB);
    rc_fout = rc_sh_open(out_path, RC_SH_MODE_WB);
    if (rc_fin < 0 || rc_fout < 0) {
        rc_cm4_puts("replay: cannot open the input or output file\n");
        return RC_RP_EXIT_ARGS;
    }
    uint32_t *head = rc_words;
    uint32_t left = rc_sh_read(rc_fin, head, 16u);
    int status = 0;
    if (left != 0u || head[0] != RC_RP_MAGIC_IN || head[1] != RC_RP_VERSION ||
        (head[2] != 1u && head[2] != 2u)) {
        status = RC_RP_EXIT_FORMAT;
        head[2] = 0;
        head[3] = 0;
    }
    uint32_t node_id = head[2];
    bool measure = (head[3] & RC_RP_FLAG_MEASURE) != 0u;
    head[0] = RC_RP_MAGIC_OUT;
    head[1] = RC_RP_VERSION;
    if (!rc_write_words(head, 4u)) {
        return RC_RP_EXIT_IO;
    }
    if (status == 0) {
        if (rc_node_init(&rc_node, (uint8_t)node_id, true, &rc_hal, &rc_io) != RC_OK) {
            status = RC_RP_EXIT_FORMAT;
        } else {
            rc_sim_io_init(&rc_sim, &rc_node);
            status = rc_rp_run(measure);
        }
    }
    uint32_t *w = rc_words;
    w[0] = RC_RP_SUMMARY;
    w[1] = (uint32_t)status;
    w[2] = RC_RP_SUMMARY_WORDS;
    w[3] = rc_st.ticks;
    w[4] = rc_st.frames_in;
    w[5] = rc_st.frames_out;
    w[6] = rc_cm4_stack_size();
    w[7] = rc_cm4_stack_used();
    w[8] = offset;
    w[9] = rc_cm4_clock_errors();
    w[10] = rc_node.bus.tx_errors;
    w[11] = rc_node.bus.rx_rejected;
    w[12] = 0u;
    if (!rc_write_words(w, 3u + RC_RP_SUMMARY_WORDS)) {
        status = RC_RP_EXIT_IO;
    }
    (void)rc_sh_close(rc_fin);
    (void)rc_sh_close(rc_fout);
    return status;
}
