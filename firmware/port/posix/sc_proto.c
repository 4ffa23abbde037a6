/* socketcand rawmode protocol, client side (see sc_proto.h). */
#include "sc_proto.h"

#include <stdio.h>
#include <string.h>

void sc_scanner_init(sc_scanner_t *s)
{
    s->len = 0;
    s->in_elem = false;
    s->overflow = false;
}

sc_kind_t sc_scanner_byte(sc_scanner_t *s, uint8_t b, sc_frame_t *out)
{
    if (!s->in_elem) {
        if (b == '<') {
            s->in_elem = true;
            s->overflow = false;
            s->len = 0;
            s->elem[s->len++] = '<';
            return SC_NONE;
        }
        if (b == ' ' || b == '\n' || b == '\r' || b == '\t') {
            return SC_NONE;
        }
        return SC_MALFORMED; /* stray byte between elements */
    }
    if (s->len < SC_ELEM_MAX) {
        s->elem[s->len++] = (char)b;
    } else {
        s->overflow = true;
    }
    if (b != '>') {
        return SC_NONE;
    }
    s->in_elem = false;
    if (s->overflow) {
        return SC_MALFORMED;
    }
    s->elem[s->len] = '\0';
    return sc_parse_element(s->elem, s->len, out);
}

static int sc_hexval(char c)
{
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    return -1;
}

/* Split into at most max tokens separated by single or multiple spaces. */
static int sc_tokens(char *text, char **tok, int max)
{
    int n = 0;
    char *p = text;
    while (*p != '\0') {
        while (*p == ' ') {
            *p++ = '\0';
        }
        if (*p == '\0') {
            break;
        }
        if (n == max) {
            return -1;
        }
        tok[n++] = p;
        while (*p != '\0' && *p != ' ') {
            ++p;
        }
    }
    return n;
}

sc_kind_t sc_parse_element(const char *elem, size_t len, sc_frame_t *out)
{
    if (len < 3 || len > SC_ELEM_MAX || elem[0] != '<' || elem[len - 1] != '>') {
        return SC_MALFORMED;
    }
    char body[SC_ELEM_MAX + 1];
    memcpy(body, elem + 1, len - 2);
    body[len - 2] = '\0';
    for (size_t i = 0; i + 2 < len; ++i) {
        unsigned char c = (unsigned char)body[i];
        if (c < 0x20 || c > 0x7E) {
            return SC_MALFORMED;
        }
    }
    char *tok[8];
    int n = sc_tokens(body, tok, 8);
    if (n <= 0) {
        return SC_MALFORMED;
    }
    if (strcmp(tok[0], "hi") == 0) {
        return n == 1 ? SC_HI : SC_MALFORMED;
    }
    if (strcmp(tok[0], "ok") == 0) {
        return n == 1 ? SC_OK : SC_MALFORMED;
    }
    if (strcmp(tok[0], "error") == 0) {
        return SC_ERROR;
    }
    if (strcmp(tok[0], "frame") != 0) {
        return SC_UNKNOWN;
    }
    if (n != 3 && n != 4) {
        return SC_MALFORMED;
    }
    /* id */
    size_t idlen = strlen(tok[1]);
    if (idlen < 1 || idlen > 8) {
        return SC_MALFORMED;
    }
    uint32_t id = 0;
    for (size_t i = 0; i < idlen; ++i) {
        int h = sc_hexval(tok[1][i]);
        if (h < 0) {
            return SC_MALFORMED;
        }
        id = (id << 4) | (uint32_t)h;
    }
    bool ext = idlen > 3;
    if ((!ext && id > 0x7FFu) || (ext && id > 0x1FFFFFFFu)) {
        return SC_MALFORMED;
    }
    /* timestamp: digits '.' digits */
    const char *ts = tok[2];
    size_t k = 0;
    size_t digits = 0;
    while (ts[k] >= '0' && ts[k] <= '9') {
        ++k;
        ++digits;
    }
    if (digits == 0 || ts[k] != '.') {
        return SC_MALFORMED;
    }
    ++k;
    digits = 0;
    while (ts[k] >= '0' && ts[k] <= '9') {
        ++k;
        ++digits;
    }
    if (digits == 0 || ts[k] != '\0') {
        return SC_MALFORMED;
    }
    /* data */
    const char *hex = n == 4 ? tok[3] : "";
    size_t hl = strlen(hex);
    if ((hl % 2u) != 0u || hl > 16u) {
        return SC_MALFORMED;
    }
    for (size_t i = 0; i < hl; i += 2) {
        int hi = sc_hexval(hex[i]);
        int lo = sc_hexval(hex[i + 1]);
        if (hi < 0 || lo < 0) {
            return SC_MALFORMED;
        }
        out->data[i / 2] = (uint8_t)((hi << 4) | lo);
    }
    out->id = id;
    out->extended = ext;
    out->len = (uint8_t)(hl / 2u);
    return SC_FRAME;
}

int sc_format_send(const sc_frame_t *f, char *buf, size_t cap)
{
    if (f->len > 8u || cap < 64u) {
        return -1;
    }
    int n = snprintf(buf, cap, f->extended ? "< send %08X %u" : "< send %03X %u", (unsigned)f->id,
                     (unsigned)f->len);
    if (n < 0) {
        return -1;
    }
    for (uint8_t i = 0; i < f->len; ++i) {
        n += snprintf(buf + n, cap - (size_t)n, " %02X", (unsigned)f->data[i]);
    }
    n += snprintf(buf + n, cap - (size_t)n, " >");
    return n;
}
