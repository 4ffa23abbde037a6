/* Fuzz harness: the serial console (firmware/src/rc_console.c, rc_text.c, rc_crc16.c) through
 * rc_console_feed, the entry point of the POSIX port (firmware/port/posix/main.c) and the
 * Cortex-M4 image.
 *
 * Input: a flags byte, a seed byte, then the byte stream.
 *   flags bit 0  machine mode: the harness first sends "crc on", then splits the rest at '\n'
 *                and ends every piece in its correct "*XXXX" (CRC-16) and a line end, so the
 *                commands behind the CRC check are reached;
 *         bit 1  the parameter store fails (`set` must then change nothing);
 *         bit 2  node 2 instead of node 1;
 *         bit 3  advance the node's clock between lines (commands meet moving states);
 *         bit 4  "\r\n" replies (pty) instead of "\n" (stdio).
 *   The seed cuts the stream into feed() calls of varying size (partial lines).
 *
 * Invariants (abort = finding):
 *   - a reply comes only while a line end is fed, at most one per line end, and exactly one for
 *     a line with visible text or a bad byte (or, in machine mode, any text) and none for an
 *     empty line;
 *   - a reply fits the reply buffer, ends in its line end, is printable ASCII otherwise, and in
 *     machine mode ends in "*XXXX", the CRC-16 of the text before the '*';
 *   - lines_ok + lines_rejected counts the replies; lines_rejected only grows, with each "err";
 *   - an "err" reply leaves the node exactly as it was before the line.
 */
#include "fuzz_common.h"
#include "rc_console.h"
#include "rc_crc16.h"
#include "rc_sim_io.h"

#define FZ_STREAM_MAX 8192u

static struct {
    rc_node_t node;
    rc_node_t before;
    rc_console_t con;
    rc_hal_t hal;
    rc_sim_io_t sim; /* the node's I/O as the POSIX port wires it */
    rc_io_port_t io;
    bool store_fail;
    bool in_line_end;
    unsigned replies_now;
    uint32_t replies;
    uint32_t rejected;
    bool machine; /* the mode, as the replies announce it */
    const char *eol;
    uint32_t rng;
    uint8_t stream[FZ_STREAM_MAX];
} g;

static uint32_t fz_rand(void)
{
    uint32_t x = g.rng;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    g.rng = x;
    return x;
}

static int fz_can_send(void *ctx, uint32_t id, const uint8_t *data, uint8_t len)
{
    (void)ctx;
    (void)data;
    FZ_CHECK(id <= 0x7FFu && len <= 8u, "frame id 0x%X len %u", (unsigned)id, (unsigned)len);
    return 0;
}

static int fz_store(void *ctx, const rc_params_t *params)
{
    (void)ctx;
    FZ_CHECK(rc_params_check(params) == RC_OK, "an inconsistent parameter set reached storage");
    return g.store_fail ? -1 : 0;
}

static bool starts_with(const char *s, size_t n, const char *prefix)
{
    size_t k = strlen(prefix);
    return n >= k && memcmp(s, prefix, k) == 0;
}

static bool equals(const char *s, size_t n, const char *text)
{
    return n == strlen(text) && memcmp(s, text, n) == 0;
}

static void fz_write(void *ctx, const char *data, size_t len)
{
    (void)ctx;
    FZ_CHECK(g.in_line_end, "a reply while no line end was fed");
    FZ_CHECK(++g.replies_now == 1u, "two replies for one line");
    g.replies++;
    size_t el = strlen(g.eol);
    FZ_CHECK(len > el && len <= RC_TEXT_CAP - 1u, "reply length %zu", len);
    FZ_CHECK(memcmp(data + len - el, g.eol, el) == 0, "reply '%.*s' without its line end",
             (int)len, data);
    size_t body = len - el;
    for (size_t i = 0; i < body; ++i) {
        unsigned char c = (unsigned char)data[i];
        FZ_CHECK(c >= 0x20u && c <= 0x7Eu, "byte 0x%02X in reply '%.*s'", c, (int)body, data);
    }
    bool crc_on = starts_with(data, body, "ok crc on") && (body == 9u || data[9] == '*');
    size_t text = body;
    if (g.machine || crc_on) {
        FZ_CHECK(body >= 5u && data[body - 5u] == '*', "machine-mode reply '%.*s' without CRC",
                 (int)body, data);
        unsigned want = 0;
        for (size_t k = body - 4u; k < body; ++k) {
            char c = data[k];
            FZ_CHECK((c >= '0' && c <= '9') || (c >= 'A' && c <= 'F'), "CRC digit '%c'", c);
            want = want * 16u + (unsigned)(c <= '9' ? c - '0' : c - 'A' + 10);
        }
        text = body - 5u;
        FZ_CHECK(rc_crc16((const uint8_t *)data, text) == want, "wrong CRC in '%.*s'", (int)body,
                 data);
    }
    bool err = starts_with(data, text, "err");
    if (err) {
        g.rejected++;
        FZ_CHECK(memcmp(&g.node, &g.before, sizeof g.node) == 0,
                 "'%.*s': a rejected line changed the node", (int)text, data);
    }
    FZ_CHECK(g.con.lines_rejected == g.rejected, "lines_rejected %u, %u err replies",
             (unsigned)g.con.lines_rejected, (unsigned)g.rejected);
    FZ_CHECK(g.con.lines_ok + g.con.lines_rejected == g.replies, "line counters vs replies");
    if (equals(data, text, "ok crc on")) {
        g.machine = true;
    } else if (equals(data, text, "ok crc off")) {
        g.machine = false;
    }
}

/* What the current line has seen since the last line end. */
typedef struct {
    char text[RC_CONSOLE_LINE_MAX + 1]; /* the line as the console holds it, while unedited */
    size_t chars;  /* printable bytes and tabs */
    bool visible;  /* a byte other than space or tab */
    bool edited;   /* backspace or DEL */
    bool bad;      /* another control byte */
    bool after_cr;
} fz_line_t;

/* A machine-mode line that is only spaces and the correct "*XXXX" of those spaces. */
static bool fz_crc_only(const char *text, size_t n)
{
    if (n < 5u || n > RC_CONSOLE_LINE_MAX || text[n - 5u] != '*') {
        return false;
    }
    unsigned v = 0;
    for (size_t k = n - 4u; k < n; ++k) {
        char c = text[k];
        int h = c >= '0' && c <= '9' ? c - '0' : c >= 'A' && c <= 'F' ? c - 'A' + 10
                : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
        if (h < 0) {
            return false;
        }
        v = v * 16u + (unsigned)h;
    }
    for (size_t k = 0; k + 5u < n; ++k) {
        if (text[k] != ' ') {
            return false;
        }
    }
    return rc_crc16((const uint8_t *)text, n - 5u) == v;
}

static void fz_feed_run(const uint8_t *p, size_t n, bool chunked)
{
    while (n > 0u) {
        size_t k = chunked ? 1u + fz_rand() % 17u : n;
        if (k > n) {
            k = n;
        }
        rc_console_feed(&g.con, p, k);
        p += k;
        n -= k;
    }
}

/* A terminal key's escape sequence (ECMA-48: ESC [ parameter/intermediate bytes 0x20..0x3F, a
 * final byte 0x40..0x7E; ESC O and one printable byte), which the console drops: true when b is
 * one of its bytes.  A lone ESC is dropped, an ESC always starts a new sequence, and no other
 * control byte is part of one. */
static bool fz_in_escape(uint8_t *state, uint8_t b)
{
    bool printable = b >= 0x20u && b <= 0x7Eu;
    uint8_t s = *state;
    *state = b == 0x1Bu ? 1u : 0u;
    if (b == 0x1Bu) {
        return true;
    }
    if (s == 1u) {
        *state = b == '[' ? 2u : b == 'O' ? 3u : 0u;
        return *state != 0u;
    }
    if (s == 2u) {
        *state = printable && b < 0x40u ? 2u : 0u;
        return printable;
    }
    return s == 3u && printable;
}

static void fz_run_stream(const uint8_t *s, size_t n, bool step, bool chunked)
{
    fz_line_t line = {0};
    uint8_t esc = 0;
    size_t run = 0; /* start of the bytes not yet fed */
    uint32_t now = 0;
    for (size_t i = 0; i < n; ++i) {
        uint8_t b = s[i];
        if (fz_in_escape(&esc, b)) {
            line.after_cr = false;
            continue;
        }
        if (b == 0x03u) { /* Ctrl-C: the line so far is dropped */
            memset(&line, 0, sizeof line);
            continue;
        }
        if (b != '\r' && b != '\n') {
            if (b == 0x08u || b == 0x7Fu) {
                line.edited = true;
            } else if (b == '\t' || (b >= 0x20u && b <= 0x7Eu)) {
                if (line.chars < RC_CONSOLE_LINE_MAX) {
                    line.text[line.chars] = b == '\t' ? ' ' : (char)b;
                }
                line.chars++;
                line.visible = line.visible || (b != ' ' && b != '\t');
            } else {
                line.bad = true;
            }
            line.after_cr = false;
            continue;
        }
        fz_feed_run(s + run, i - run, chunked);
        run = i + 1u;
        bool swallowed = b == '\n' && line.after_cr;
        int expect; /* replies expected: 0, 1, or -1 when either */
        if (swallowed) {
            expect = 0;
        } else if (line.edited) {
            expect = -1;
        } else if (line.bad || line.chars > RC_CONSOLE_LINE_MAX || line.visible) {
            expect = 1;
        } else if (line.chars == 0u || !g.machine) {
            expect = 0; /* empty, or spaces only */
        } else {
            expect = 1; /* spaces only in machine mode: a line without its CRC */
        }
        if (g.machine && expect == 1 && !line.bad && fz_crc_only(line.text, line.chars)) {
            expect = 0; /* the CRC of an empty command: an empty line, answered by nothing */
        }
        bool machine_before = g.machine;
        memcpy(&g.before, &g.node, sizeof g.node);
        g.in_line_end = true;
        g.replies_now = 0;
        rc_console_feed(&g.con, &b, 1u);
        g.in_line_end = false;
        FZ_CHECK(expect < 0 || g.replies_now == (unsigned)expect,
                 "%u replies, expected %d (chars %zu visible %d bad %d machine %d)",
                 g.replies_now, expect, line.chars, line.visible, line.bad, machine_before);
        if (!swallowed) {
            memset(&line, 0, sizeof line);
        }
        line.after_cr = b == '\r';
        if (step) {
            now += 1u + fz_rand() % 200u;
            rc_node_step(&g.node, now);
        }
    }
    fz_feed_run(s + run, n - run, chunked); /* a partial line stays pending */
}

static size_t fz_put(size_t at, const void *p, size_t n)
{
    if (at + n > FZ_STREAM_MAX) {
        return at;
    }
    memcpy(g.stream + at, p, n);
    return at + n;
}

/* Machine mode: "crc on", then every piece with its CRC and a line end. */
static size_t fz_machine_stream(fz_in_t *in)
{
    size_t at = fz_put(0, "crc on\n", 7u);
    static const char *const ends[] = {"\n", "\r", "\r\n"};
    while (fz_more(in)) {
        const uint8_t *piece = in->p;
        size_t len = 0;
        while (len < in->n && in->p[len] != '\n') {
            ++len;
        }
        in->p += len < in->n ? len + 1u : len;
        in->n -= len < in->n ? len + 1u : len;
        uint8_t text[256];
        size_t tl = len < sizeof text ? len : sizeof text;
        for (size_t k = 0; k < tl; ++k) {
            text[k] = piece[k] == '\t' ? ' ' : piece[k]; /* the console reads a tab as a space */
        }
        char crc[8];
        snprintf(crc, sizeof crc, "*%04X", (unsigned)rc_crc16(text, tl));
        at = fz_put(at, piece, len);
        at = fz_put(at, crc, 5u);
        const char *end = ends[fz_rand() % 3u];
        at = fz_put(at, end, strlen(end));
    }
    return at;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > FZ_STREAM_MAX / 2u) {
        return 0;
    }
    fz_in_t in = {data, size};
    uint8_t flags = fz_u8(&in);
    uint8_t seed = fz_u8(&in);
    g.rng = 0x9E3779B9u ^ ((uint32_t)seed << 8) ^ flags;
    g.store_fail = (flags & 2u) != 0u;
    g.eol = (flags & 16u) != 0u ? "\r\n" : "\n";
    g.hal.ctx = NULL;
    g.hal.can_send = fz_can_send;
    g.hal.params_store = fz_store;
    g.replies = 0;
    g.rejected = 0;
    g.machine = false;
    g.in_line_end = false;
    g.io.ctx = &g.sim;
    g.io.out = rc_sim_io_out;
    FZ_CHECK(rc_node_init(&g.node, (flags & 4u) != 0u ? 2u : 1u, false, &g.hal, &g.io) == RC_OK,
             "init");
    rc_sim_io_init(&g.sim, &g.node);
    rc_console_init(&g.con, &g.node, fz_write, NULL, g.eol);
    bool chunked = (seed & 1u) != 0u;
    bool step = (flags & 8u) != 0u;
    if ((flags & 1u) != 0u) {
        size_t n = fz_machine_stream(&in);
        fz_run_stream(g.stream, n, step, chunked);
    } else {
        fz_run_stream(in.p, in.n, step, chunked);
    }
    return 0;
}
