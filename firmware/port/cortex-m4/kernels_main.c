/* ringclimb Cortex-M4 port — the kernel-vector image (build/cortex-m4/kernels.elf).
 *
 * Reads a stream of records from an input file, runs the core's kernels on every item and writes
 * one result record per input record to an output file, both over semihosting.  hil/target.py
 * writes the inputs, runs the same items through the host build and compares bit for bit.
 *
 * Command line (QEMU: -semihosting-config ...,arg=kernels.elf,arg=IN,arg=OUT): IN and OUT are
 * paths on the host, relative to the emulator's working directory; default "kv_in.bin" and
 * "kv_out.bin".
 *
 * Format (little-endian 32-bit words):
 *   input   magic RC_KV_MAGIC_IN, version; records; an END record.
 *           record = kind, flags, n_items, item_words, then n_items * item_words words.
 *   output  magic RC_KV_MAGIC_OUT, version; per input record one record
 *           kind, status, n_items, item_words, then n_items * item_words words,
 *           and last a SUMMARY record (one item: stack size, stack high-water mark, clock
 *           calibration constant, clock errors, records processed, 3 words reserved).
 *   flags   bit 0 (MEASURE): run item by item and append to each output item its instruction
 *           counts (valid only under `qemu -icount shift=0`; see rc_cm4_clock.S).
 * Kinds and item layouts (words; int64 as low, high) are listed in rc_kv_specs below and mirrored
 * in hil/target.py.  Unmeasured records go through the batch entry points of
 * firmware/test/rc_batch.c in chunks, exactly as the host library does; measured records call the
 * kernels one item at a time with the same semantics.
 *
 * Exit status: 0, or RC_KV_EXIT_* below (the output file then ends with the failing record's
 * status).  New record kinds (e.g. the replay of a node's recorded per-tick inputs) slot in as
 * further entries of rc_kv_specs with their own handler.
 */
#include "rc_batch.h"
#include "rc_cm4.h"
#include "rc_semihost.h"

int main(void);

#define RC_KV_MAGIC_IN 0x31564B52u  /* "RKV1" */
#define RC_KV_MAGIC_OUT 0x314F4B52u /* "RKO1" */
#define RC_KV_VERSION 1u
#define RC_KV_FLAG_MEASURE 0x1u

enum {
    RC_KV_END = 0,
    RC_KV_ROBOT = 1,
    RC_KV_ISQRT = 2,
    RC_KV_SINCOS = 3,
    RC_KV_EULER = 4,
    RC_KV_FIT = 5,
    RC_KV_POSE_STEP = 6,
    RC_KV_IK = 7,
    RC_KV_INTERVAL = 8,
    RC_KV_SPIN = 9,
    RC_KV_GUARD = 10,
    RC_KV_SUMMARY = 15,
};

enum {
    RC_KV_OK = 0,
    RC_KV_ERR_KIND = 1,   /* unknown record kind */
    RC_KV_ERR_SHAPE = 2,  /* item_words does not match the kind */
    RC_KV_ERR_IO = 3,     /* short read or write */
    RC_KV_ERR_HEADER = 4, /* bad magic or version */
};

#define RC_KV_EXIT_ARGS 2
#define RC_KV_EXIT_FORMAT 3
#define RC_KV_EXIT_IO 4

#define RC_KV_CHUNK 32u
#define RC_KV_IN_MAX 16u  /* largest item_words of an input */
#define RC_KV_OUT_MAX 38u /* largest output item including counts */
#define RC_ROBOT_WORDS 46u

_Static_assert(sizeof(rc_robot_t) == RC_ROBOT_WORDS * 4u, "rc_robot_t is 46 int32 words");

typedef void (*rc_kv_run_fn)(const int32_t *in, int32_t *out, uint32_t n, bool measure);

typedef struct {
    uint32_t kind;
    uint32_t in_words;
    uint32_t out_words;   /* results per item */
    uint32_t count_words; /* instruction counts appended per item when measured */
    rc_kv_run_fn run;
} rc_kv_spec_t;

static rc_robot_t rc_robot;
static int32_t rc_in[RC_KV_CHUNK * RC_KV_IN_MAX];
static int32_t rc_out[RC_KV_CHUNK * RC_KV_OUT_MAX];
static rc_cm4_clock_raw_t rc_t0;
static rc_cm4_clock_raw_t rc_t1;

/* Time one statement; the count lands in `count` (0 if the stamps were inconsistent). */
#define RC_MEASURE(count, stmt)                                                                    \
    do {                                                                                           \
        rc_cm4_clock_sample(&rc_t0);                                                               \
        stmt;                                                                                      \
        rc_cm4_clock_sample(&rc_t1);                                                               \
        (void)rc_cm4_clock_elapsed(&rc_t0, &rc_t1, &(count));                                     \
    } while (0)

static uint64_t rc_u64(const int32_t *w)
{
    return (uint64_t)(uint32_t)w[0] | ((uint64_t)(uint32_t)w[1] << 32);
}

static int32_t rc_w(uint32_t v)
{
    return (int32_t)v;
}

static void rc_load_pose(const int32_t *w, rc_pose_t *pose)
{
    for (int c = 0; c < 3; ++c) {
        pose->p_um[c] = w[c];
    }
    for (int k = 0; k < 9; ++k) {
        pose->r.m[k] = w[3 + k];
    }
}

static void rc_store_pose(const rc_pose_t *pose, int32_t *w)
{
    for (int c = 0; c < 3; ++c) {
        w[c] = pose->p_um[c];
    }
    for (int k = 0; k < 9; ++k) {
        w[3 + k] = pose->r.m[k];
    }
}

static void rc_store_fit(const rc_fit_out_t *f, int rc, int32_t *w)
{
    w[0] = f->dx_um;
    w[1] = f->dy_um;
    w[2] = f->r_um;
    w[3] = f->dx_q8;
    w[4] = f->dy_q8;
    w[5] = f->r_q8;
    w[6] = rc;
}

static void rc_store_ik(const rc_ik_out_t *ik, int rc, int32_t *w)
{
    for (int k = 0; k < RC_LEGS; ++k) {
        w[k] = ik->len_um[k];
        w[RC_LEGS + k] = ik->len_q8[k];
    }
    w[2 * RC_LEGS] = rc;
    w[2 * RC_LEGS + 1] = ik->leg;
}

/* ---------------------------------------------------------------- kernels */

/* isqrt: in x (u64) -> rc_isqrt64(x), rc_isqrt64_floor(x); count: rc_isqrt64 */
static void rc_run_isqrt(const int32_t *in, int32_t *out, uint32_t n, bool measure)
{
    static uint64_t x[RC_KV_CHUNK];
    static uint32_t root[RC_KV_CHUNK];
    for (uint32_t i = 0; i < n; ++i) {
        x[i] = rc_u64(&in[2u * i]);
    }
    if (!measure) {
        rc_batch_isqrt(n, x, root);
        for (uint32_t i = 0; i < n; ++i) {
            out[2u * i] = rc_w(root[i]);
            out[2u * i + 1u] = rc_w(rc_isqrt64_floor(x[i]));
        }
        return;
    }
    for (uint32_t i = 0; i < n; ++i) {
        int32_t *o = &out[3u * i];
        uint32_t r = 0;
        uint32_t count = 0;
        RC_MEASURE(count, r = rc_isqrt64(x[i]));
        o[0] = rc_w(r);
        o[1] = rc_w(rc_isqrt64_floor(x[i]));
        o[2] = rc_w(count);
    }
}

/* sincos: in bam -> sin, cos (Q30); count: rc_sincos */
static void rc_run_sincos(const int32_t *in, int32_t *out, uint32_t n, bool measure)
{
    static uint32_t bam[RC_KV_CHUNK];
    static int32_t s[RC_KV_CHUNK];
    static int32_t c[RC_KV_CHUNK];
    for (uint32_t i = 0; i < n; ++i) {
        bam[i] = (uint32_t)in[i];
    }
    if (!measure) {
        rc_batch_sincos(n, bam, s, c);
        for (uint32_t i = 0; i < n; ++i) {
            out[2u * i] = s[i];
            out[2u * i + 1u] = c[i];
        }
        return;
    }
    for (uint32_t i = 0; i < n; ++i) {
        int32_t *o = &out[3u * i];
        q30_t sv = 0;
        q30_t cv = 0;
        uint32_t count = 0;
        RC_MEASURE(count, rc_sincos(bam[i], &sv, &cv));
        o[0] = sv;
        o[1] = cv;
        o[2] = rc_w(count);
    }
}

/* euler: in roll, pitch, yaw (i64 µdeg) -> R (9 x Q30); count: 3 x rc_udeg_to_bam + rotation */
static void rc_run_euler(const int32_t *in, int32_t *out, uint32_t n, bool measure)
{
    static int64_t ang[3u * RC_KV_CHUNK];
    static int32_t r[9u * RC_KV_CHUNK];
    for (uint32_t i = 0; i < 3u * n; ++i) {
        ang[i] = (int64_t)rc_u64(&in[2u * i]);
    }
    if (!measure) {
        rc_batch_euler(n, ang, r);
        for (uint32_t i = 0; i < 9u * n; ++i) {
            out[i] = r[i];
        }
        return;
    }
    for (uint32_t i = 0; i < n; ++i) {
        int32_t *o = &out[10u * i];
        const int64_t *a = &ang[3u * i];
        rc_mat3_q30_t m;
        uint32_t count = 0;
        RC_MEASURE(count, rc_mat3_from_euler_zyx(rc_udeg_to_bam(a[0]), rc_udeg_to_bam(a[1]),
                                                 rc_udeg_to_bam(a[2]), &m));
        for (int k = 0; k < 9; ++k) {
            o[k] = m.m[k];
        }
        o[9] = rc_w(count);
    }
}

/* fit: in d1, d2, d3 (µm) -> dx, dy, r (µm), dx, dy, r (q8), code; count: rc_fit_circle3 */
static void rc_run_fit(const int32_t *in, int32_t *out, uint32_t n, bool measure)
{
    static int32_t res[6u * RC_KV_CHUNK];
    static int32_t code[RC_KV_CHUNK];
    if (!measure) {
        rc_batch_fit(&rc_robot, n, in, res, code);
        for (uint32_t i = 0; i < n; ++i) {
            for (uint32_t k = 0; k < 6u; ++k) {
                out[7u * i + k] = res[6u * i + k];
            }
            out[7u * i + 6u] = code[i];
        }
        return;
    }
    for (uint32_t i = 0; i < n; ++i) {
        rc_fit_out_t f = {0, 0, 0, 0, 0, 0};
        int rc = 0;
        uint32_t count = 0;
        RC_MEASURE(count, rc = rc_fit_circle3(&rc_robot, &in[3u * i], &f));
        rc_store_fit(&f, rc, &out[8u * i]);
        out[8u * i + 7u] = rc_w(count);
    }
}

/* pose step: in p (3), R (9), dx, dy, delta -> p', R', code; count: rc_pose_step.  On an error
 * the output pose is the input pose (as rc_batch_pose_step leaves it). */
static void rc_run_pose_step(const int32_t *in, int32_t *out, uint32_t n, bool measure)
{
    static int32_t p[3u * RC_KV_CHUNK];
    static int32_t r[9u * RC_KV_CHUNK];
    static int32_t st[3u * RC_KV_CHUNK];
    static int32_t op[3u * RC_KV_CHUNK];
    static int32_t orr[9u * RC_KV_CHUNK];
    static int32_t code[RC_KV_CHUNK];
    if (!measure) {
        for (uint32_t i = 0; i < n; ++i) {
            const int32_t *w = &in[15u * i];
            for (uint32_t k = 0; k < 3u; ++k) {
                p[3u * i + k] = w[k];
                st[3u * i + k] = w[12u + k];
            }
            for (uint32_t k = 0; k < 9u; ++k) {
                r[9u * i + k] = w[3u + k];
            }
        }
        rc_batch_pose_step(n, p, r, st, op, orr, code);
        for (uint32_t i = 0; i < n; ++i) {
            int32_t *o = &out[13u * i];
            for (uint32_t k = 0; k < 3u; ++k) {
                o[k] = op[3u * i + k];
            }
            for (uint32_t k = 0; k < 9u; ++k) {
                o[3u + k] = orr[9u * i + k];
            }
            o[12] = code[i];
        }
        return;
    }
    for (uint32_t i = 0; i < n; ++i) {
        const int32_t *w = &in[15u * i];
        int32_t *o = &out[14u * i];
        rc_pose_t pin;
        rc_load_pose(w, &pin);
        rc_pose_t pout = pin;
        int rc = 0;
        uint32_t count = 0;
        RC_MEASURE(count, rc = rc_pose_step(&pin, w[12], w[13], w[14], &pout));
        rc_store_pose(&pout, o);
        o[12] = rc;
        o[13] = rc_w(count);
    }
}

/* ik: in p (3), R (9) -> len_um (6), len_q8 (6), code, leg; count: rc_ik */
static void rc_run_ik(const int32_t *in, int32_t *out, uint32_t n, bool measure)
{
    static int32_t p[3u * RC_KV_CHUNK];
    static int32_t r[9u * RC_KV_CHUNK];
    static int32_t len_um[6u * RC_KV_CHUNK];
    static int32_t len_q8[6u * RC_KV_CHUNK];
    static int32_t code[RC_KV_CHUNK];
    static int32_t leg[RC_KV_CHUNK];
    if (!measure) {
        for (uint32_t i = 0; i < n; ++i) {
            for (uint32_t k = 0; k < 3u; ++k) {
                p[3u * i + k] = in[12u * i + k];
            }
            for (uint32_t k = 0; k < 9u; ++k) {
                r[9u * i + k] = in[12u * i + 3u + k];
            }
        }
        rc_batch_ik(&rc_robot, n, p, r, len_um, len_q8, code, leg);
        for (uint32_t i = 0; i < n; ++i) {
            int32_t *o = &out[14u * i];
            for (uint32_t k = 0; k < 6u; ++k) {
                o[k] = len_um[6u * i + k];
                o[6u + k] = len_q8[6u * i + k];
            }
            o[12] = code[i];
            o[13] = leg[i];
        }
        return;
    }
    for (uint32_t i = 0; i < n; ++i) {
        rc_pose_t pose;
        rc_ik_out_t ik;
        rc_load_pose(&in[12u * i], &pose);
        int rc = 0;
        uint32_t count = 0;
        RC_MEASURE(count, rc = rc_ik(&rc_robot, &pose, &ik));
        rc_store_ik(&ik, rc, &out[15u * i]);
        out[15u * i + 14u] = rc_w(count);
    }
}

/* guard: in p (3), R (9) -> rc_ik_guard's verdict; count: rc_ik_guard */
static void rc_run_guard(const int32_t *in, int32_t *out, uint32_t n, bool measure)
{
    for (uint32_t i = 0; i < n; ++i) {
        rc_pose_t pose;
        rc_load_pose(&in[12u * i], &pose);
        if (!measure) {
            out[i] = rc_ik_guard(&rc_robot, &pose);
            continue;
        }
        int rc = 0;
        uint32_t count = 0;
        RC_MEASURE(count, rc = rc_ik_guard(&rc_robot, &pose));
        out[2u * i] = rc;
        out[2u * i + 1u] = rc_w(count);
    }
}

/* One control interval: centring fit of the readings, pose update by the fitted centre offset
 * and delta, IK of the new pose.  A failed fit steps with (0, 0); a failed step leaves the pose
 * as it was and the IK runs on it. */
typedef struct {
    rc_fit_out_t fit;
    int fit_rc;
    rc_pose_t next;
    int step_rc;
    rc_ik_out_t ik;
    int ik_rc;
} rc_interval_t;

static void rc_interval(const rc_pose_t *pose, const int32_t d_um[RC_SENSORS], int32_t delta_um,
                        rc_interval_t *res)
{
    rc_fit_out_t f = {0, 0, 0, 0, 0, 0};
    res->fit_rc = rc_fit_circle3(&rc_robot, d_um, &f);
    res->fit = f;
    int32_t dx = res->fit_rc == RC_OK ? f.dx_um : 0;
    int32_t dy = res->fit_rc == RC_OK ? f.dy_um : 0;
    res->next = *pose;
    res->step_rc = rc_pose_step(pose, dx, dy, delta_um, &res->next);
    res->ik_rc = rc_ik(&rc_robot, &res->next, &res->ik);
}

static void rc_store_interval(const rc_interval_t *res, int32_t *o)
{
    rc_store_fit(&res->fit, res->fit_rc, o);
    rc_store_pose(&res->next, &o[7]);
    o[19] = res->step_rc;
    rc_store_ik(&res->ik, res->ik_rc, &o[20]);
}

/* interval: in p (3), R (9), d (3), delta -> fit (7), pose' + code (13), ik (14);
 * counts: fit, pose step, ik (each timed on its own) and the whole interval (timed in one). */
static void rc_run_interval(const int32_t *in, int32_t *out, uint32_t n, bool measure)
{
    for (uint32_t i = 0; i < n; ++i) {
        const int32_t *w = &in[16u * i];
        rc_pose_t pose;
        rc_load_pose(w, &pose);
        rc_interval_t res;
        if (!measure) {
            rc_interval(&pose, &w[12], w[15], &res);
            rc_store_interval(&res, &out[34u * i]);
            continue;
        }
        int32_t *o = &out[38u * i];
        uint32_t c_fit = 0;
        uint32_t c_step = 0;
        uint32_t c_ik = 0;
        uint32_t c_all = 0;
        /* parts, each timed */
        rc_fit_out_t f = {0, 0, 0, 0, 0, 0};
        RC_MEASURE(c_fit, res.fit_rc = rc_fit_circle3(&rc_robot, &w[12], &f));
        res.fit = f;
        int32_t dx = res.fit_rc == RC_OK ? f.dx_um : 0;
        int32_t dy = res.fit_rc == RC_OK ? f.dy_um : 0;
        res.next = pose;
        RC_MEASURE(c_step, res.step_rc = rc_pose_step(&pose, dx, dy, w[15], &res.next));
        RC_MEASURE(c_ik, res.ik_rc = rc_ik(&rc_robot, &res.next, &res.ik));
        /* the whole interval in one (same inputs, same results) */
        rc_interval_t again;
        RC_MEASURE(c_all, rc_interval(&pose, &w[12], w[15], &again));
        rc_store_interval(&res, o);
        o[34] = rc_w(c_fit);
        o[35] = rc_w(c_step);
        o[36] = rc_w(c_ik);
        o[37] = again.ik_rc == res.ik_rc && again.step_rc == res.step_rc ? rc_w(c_all) : 0;
    }
}

/* spin: in n >= 1 -> (nothing); count: a loop of exactly 2 n + 1 instructions */
static void rc_run_spin(const int32_t *in, int32_t *out, uint32_t n, bool measure)
{
    for (uint32_t i = 0; i < n; ++i) {
        uint32_t loops = (uint32_t)in[i] > 0u ? (uint32_t)in[i] : 1u;
        uint32_t count = 0;
        if (measure) {
            RC_MEASURE(count, rc_cm4_spin(loops));
            out[i] = rc_w(count);
        } else {
            rc_cm4_spin(loops);
        }
    }
}

static const rc_kv_spec_t rc_kv_specs[] = {
    {RC_KV_ISQRT, 2u, 2u, 1u, rc_run_isqrt},
    {RC_KV_SINCOS, 1u, 2u, 1u, rc_run_sincos},
    {RC_KV_EULER, 6u, 9u, 1u, rc_run_euler},
    {RC_KV_FIT, 3u, 7u, 1u, rc_run_fit},
    {RC_KV_POSE_STEP, 15u, 13u, 1u, rc_run_pose_step},
    {RC_KV_IK, 12u, 14u, 1u, rc_run_ik},
    {RC_KV_INTERVAL, 16u, 34u, 4u, rc_run_interval},
    {RC_KV_SPIN, 1u, 0u, 1u, rc_run_spin},
    {RC_KV_GUARD, 12u, 1u, 1u, rc_run_guard},
};

#define RC_N_SPECS (sizeof rc_kv_specs / sizeof rc_kv_specs[0])

/* ---------------------------------------------------------------- I/O */

static int32_t rc_fin = -1;
static int32_t rc_fout = -1;

static bool rc_read_words(int32_t *w, uint32_t n)
{
    uint32_t len = 4u * n;
    return len == 0u || rc_sh_read(rc_fin, w, len) == 0u;
}

static bool rc_write_words(const int32_t *w, uint32_t n)
{
    uint32_t len = 4u * n;
    return len == 0u || rc_sh_write(rc_fout, w, len) == 0u;
}

static bool rc_write_header(uint32_t kind, uint32_t status, uint32_t n_items, uint32_t item_words)
{
    const int32_t h[4] = {rc_w(kind), rc_w(status), rc_w(n_items), rc_w(item_words)};
    return rc_write_words(h, 4u);
}

static int rc_run_record(uint32_t kind, uint32_t flags, uint32_t n_items, uint32_t item_words)
{
    if (kind == RC_KV_ROBOT) {
        if (n_items != 1u || item_words != RC_ROBOT_WORDS) {
            (void)rc_write_header(kind, RC_KV_ERR_SHAPE, 0u, 0u);
            return RC_KV_EXIT_FORMAT;
        }
        static int32_t w[RC_ROBOT_WORDS];
        if (!rc_read_words(w, RC_ROBOT_WORDS)) {
            return RC_KV_EXIT_IO;
        }
        int32_t *dst = (int32_t *)(void *)&rc_robot;
        for (uint32_t k = 0; k < RC_ROBOT_WORDS; ++k) {
            dst[k] = w[k];
        }
        return rc_write_header(kind, RC_KV_OK, 0u, 0u) ? 0 : RC_KV_EXIT_IO;
    }
    const rc_kv_spec_t *spec = NULL;
    for (size_t k = 0; k < RC_N_SPECS; ++k) {
        if (rc_kv_specs[k].kind == kind) {
            spec = &rc_kv_specs[k];
        }
    }
    if (spec == NULL) {
        (void)rc_write_header(kind, RC_KV_ERR_KIND, 0u, 0u);
        return RC_KV_EXIT_FORMAT;
    }
    if (item_words != spec->in_words) {
        (void)rc_write_header(kind, RC_KV_ERR_SHAPE, 0u, 0u);
        return RC_KV_EXIT_FORMAT;
    }
    bool measure = (flags & RC_KV_FLAG_MEASURE) != 0u;
    uint32_t out_words = spec->out_words + (measure ? spec->count_words : 0u);
    if (!rc_write_header(kind, RC_KV_OK, n_items, out_words)) {
        return RC_KV_EXIT_IO;
    }
    uint32_t done = 0;
    while (done < n_items) {
        uint32_t n = n_items - done < RC_KV_CHUNK ? n_items - done : RC_KV_CHUNK;
        if (!rc_read_words(rc_in, n * spec->in_words)) {
            return RC_KV_EXIT_IO;
        }
        spec->run(rc_in, rc_out, n, measure);
        if (!rc_write_words(rc_out, n * out_words)) {
            return RC_KV_EXIT_IO;
        }
        done += n;
    }
    return 0;
}

int main(void)
{
    static char cmd[256];
    const char *in_path = "kv_in.bin";
    const char *out_path = "kv_out.bin";
    if (rc_sh_get_cmdline(cmd, (uint32_t)sizeof cmd) == 0) {
        rc_cm4_parse_args(cmd, &in_path, &out_path);
    }
    rc_robot_default(&rc_robot);
    rc_cm4_clock_init();
    uint32_t offset = rc_cm4_clock_calibrate();

    rc_fin = rc_sh_open(in_path, RC_SH_MODE_RB);
    rc_fout = rc_sh_open(out_path, RC_SH_MODE_WB);
    if (rc_fin < 0 || rc_fout < 0) {
        rc_cm4_puts("kernels: cannot open the input or output file\n");
        return RC_KV_EXIT_ARGS;
    }
    int32_t head[2];
    const int32_t out_head[2] = {rc_w(RC_KV_MAGIC_OUT), rc_w(RC_KV_VERSION)};
    if (!rc_write_words(out_head, 2u)) {
        return RC_KV_EXIT_IO;
    }
    if (!rc_read_words(head, 2u) || (uint32_t)head[0] != RC_KV_MAGIC_IN ||
        (uint32_t)head[1] != RC_KV_VERSION) {
        (void)rc_write_header(RC_KV_END, RC_KV_ERR_HEADER, 0u, 0u);
        return RC_KV_EXIT_FORMAT;
    }
    uint32_t records = 0;
    int status = 0;
    for (;;) {
        int32_t h[4];
        if (!rc_read_words(h, 4u)) {
            status = RC_KV_EXIT_IO;
            break;
        }
        uint32_t kind = (uint32_t)h[0];
        if (kind == RC_KV_END) {
            break;
        }
        status = rc_run_record(kind, (uint32_t)h[1], (uint32_t)h[2], (uint32_t)h[3]);
        if (status != 0) {
            break;
        }
        ++records;
    }
    const int32_t summary[8] = {
        rc_w(rc_cm4_stack_size()), rc_w(rc_cm4_stack_used()), rc_w(offset),
        rc_w(rc_cm4_clock_errors()), rc_w(records), 0, 0, 0,
    };
    if (!rc_write_header(RC_KV_SUMMARY, (uint32_t)status, 1u, 8u) ||
        !rc_write_words(summary, 8u)) {
        status = RC_KV_EXIT_IO;
    }
    (void)rc_sh_close(rc_fin);
    (void)rc_sh_close(rc_fout);
    return status;
}
