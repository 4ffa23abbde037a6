/* Fuzz harness: the socketcand rawmode client parser (firmware/port/posix/sc_proto.c).
 *
 * Input: a mode byte, then bytes.
 *   mode bit 0 clear: the bytes go through the element scanner one at a time, as can_io_read
 *                     feeds what the hub sends;
 *   mode bit 0 set:   the bytes are one element text for sc_parse_element, in a buffer of exactly
 *                     their length (no terminator: a read past the end is an ASan report).
 *   The other mode bits choose the buffer size handed to sc_format_send (64..190).
 *
 * Invariants: the scanner never holds more than SC_ELEM_MAX bytes; a kind is one of sc_kind_t;
 * a frame has at most 8 bytes, a standard id <= 0x7FF or an extended one <= 0x1FFFFFFF; parsing
 * the scanner's element again gives the same result; a frame printed back as
 * "< frame ID 0.0 DATA >" parses to the same frame; "< send ... >" for it fits its buffer and
 * has the frame's length and bytes.
 */
#include "fuzz_common.h"
#include "sc_proto.h"

static void check_frame(const sc_frame_t *f, size_t cap)
{
    FZ_CHECK(f->len <= 8u, "frame len %u", (unsigned)f->len);
    FZ_CHECK(f->extended ? f->id <= 0x1FFFFFFFu : f->id <= 0x7FFu, "id 0x%X ext %d",
             (unsigned)f->id, f->extended);
    /* print it back the way socketcand does and parse that */
    char text[SC_ELEM_MAX + 1];
    int n = snprintf(text, sizeof text, f->extended ? "< frame %08X 0.0 " : "< frame %03X 0.0 ",
                     (unsigned)f->id);
    for (uint8_t i = 0; i < f->len; ++i) {
        n += snprintf(text + n, sizeof text - (size_t)n, "%02X", (unsigned)f->data[i]);
    }
    n += snprintf(text + n, sizeof text - (size_t)n, " >");
    sc_frame_t back;
    memset(&back, 0xA5, sizeof back);
    sc_kind_t k = sc_parse_element(text, (size_t)n, &back);
    FZ_CHECK(k == SC_FRAME, "'%s' parsed as kind %d", text, (int)k);
    FZ_CHECK(back.id == f->id && back.extended == f->extended && back.len == f->len &&
                 memcmp(back.data, f->data, f->len) == 0,
             "'%s' parsed to a different frame", text);
    /* the send element for it */
    char buf[192];
    memset(buf, '#', sizeof buf);
    int m = sc_format_send(f, buf, cap);
    FZ_CHECK(m > 0 && (size_t)m < cap && strlen(buf) == (size_t)m, "send text length %d cap %zu",
             m, cap);
    FZ_CHECK(buf[cap] == '#' || cap == sizeof buf, "sc_format_send wrote past its buffer");
    unsigned id = 0, len = 0;
    int used = 0;
    FZ_CHECK(sscanf(buf, "< send %x %u%n", &id, &len, &used) == 2, "'%s'", buf);
    FZ_CHECK(id == f->id && len == f->len, "'%s' for id 0x%X len %u", buf, (unsigned)f->id,
             (unsigned)f->len);
    const char *p = buf + used;
    for (unsigned i = 0; i < len; ++i) {
        unsigned b = 0;
        int u = 0;
        FZ_CHECK(sscanf(p, " %2x%n", &b, &u) == 1 && b == f->data[i], "'%s' byte %u", buf, i);
        p += u;
    }
    FZ_CHECK(strcmp(p, " >") == 0, "'%s' does not end in ' >'", buf);
}

static void check_kind(sc_kind_t k)
{
    FZ_CHECK(k >= SC_NONE && k <= SC_MALFORMED, "kind %d", (int)k);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in_t in = {data, size};
    uint8_t mode = fz_u8(&in);
    size_t cap = 64u + (size_t)(mode >> 1);
    if ((mode & 1u) != 0u) {
        char *elem = malloc(in.n > 0u ? in.n : 1u);
        FZ_CHECK(elem != NULL, "malloc");
        memcpy(elem, in.p, in.n);
        sc_frame_t f;
        sc_kind_t k = sc_parse_element(elem, in.n, &f);
        check_kind(k);
        FZ_CHECK(k != SC_NONE, "a complete element parsed as none");
        if (k == SC_FRAME) {
            check_frame(&f, cap);
        }
        free(elem);
        return 0;
    }
    sc_scanner_t s;
    sc_scanner_init(&s);
    while (fz_more(&in)) {
        uint8_t b = fz_u8(&in);
        sc_frame_t f;
        sc_kind_t k = sc_scanner_byte(&s, b, &f);
        check_kind(k);
        FZ_CHECK(s.len <= SC_ELEM_MAX, "scanner holds %zu bytes", s.len);
        if (k != SC_NONE && k != SC_MALFORMED) {
            FZ_CHECK(b == '>' && !s.in_elem, "an element closed by 0x%02X", b);
            sc_frame_t again;
            sc_kind_t k2 = sc_parse_element(s.elem, s.len, &again);
            FZ_CHECK(k2 == k, "'%s': scanner says %d, parser %d", s.elem, (int)k, (int)k2);
        }
        if (k == SC_FRAME) {
            check_frame(&f, cap);
        }
    }
    return 0;
}
