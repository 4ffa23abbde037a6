/* ringclimb firmware core — text helpers (see rc_text.h). */
#include "rc_text.h"
#include "rc_fixed.h"

void rc_text_clear(rc_text_t *t)
{
    t->len = 0;
    t->truncated = false;
    t->data[0] = '\0';
}

static void rc_text_char(rc_text_t *t, char c)
{
    if (t->len + 1u >= RC_TEXT_CAP) {
        t->truncated = true;
        return;
    }
    t->data[t->len++] = c;
    t->data[t->len] = '\0';
}

void rc_text_str(rc_text_t *t, const char *s)
{
    for (size_t i = 0; s[i] != '\0' && i < RC_TEXT_CAP; ++i) {
        rc_text_char(t, s[i]);
    }
}

static void rc_text_uint(rc_text_t *t, uint64_t u, unsigned min_digits)
{
    char buf[24];
    unsigned n = 0;
    do {
        uint64_t digit;
        u = rc_udiv64(u, 10u, &digit);
        buf[n++] = (char)('0' + (int)digit);
    } while (u != 0u && n < sizeof buf);
    while (n < min_digits && n < sizeof buf) {
        buf[n++] = '0';
    }
    while (n > 0u) {
        rc_text_char(t, buf[--n]);
    }
}

void rc_text_int(rc_text_t *t, int64_t v)
{
    if (v < 0) {
        rc_text_char(t, '-');
        rc_text_uint(t, (uint64_t)0 - (uint64_t)v, 1u);
    } else {
        rc_text_uint(t, (uint64_t)v, 1u);
    }
}

void rc_text_hex(rc_text_t *t, uint32_t v, unsigned digits)
{
    static const char hex[] = "0123456789ABCDEF";
    for (unsigned i = digits; i > 0u; --i) {
        unsigned shift = 4u * (i - 1u); /* digits beyond the 8th are leading zeros */
        rc_text_char(t, shift < 32u ? hex[(v >> shift) & 0xFu] : '0');
    }
}

void rc_text_fixed(rc_text_t *t, int64_t v, unsigned decimals)
{
    uint64_t scale = 1;
    for (unsigned i = 0; i < decimals && i < 18u; ++i) {
        scale *= 10u;
    }
    uint64_t u = v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
    if (v < 0) {
        rc_text_char(t, '-');
    }
    uint64_t frac;
    rc_text_uint(t, rc_udiv64(u, scale, &frac), 1u);
    if (decimals > 0u) {
        rc_text_char(t, '.');
        rc_text_uint(t, frac, decimals);
    }
}

static bool rc_is_digit(char c)
{
    return c >= '0' && c <= '9';
}

int rc_parse_fixed(const char *s, unsigned decimals, int64_t *out)
{
    if (s == NULL || decimals > 9u) {
        return RC_ERR_SYNTAX;
    }
    size_t i = 0;
    bool neg = false;
    if (s[i] == '+' || s[i] == '-') {
        neg = s[i] == '-';
        ++i;
    }
    uint64_t int_part = 0;
    unsigned int_digits = 0;
    while (rc_is_digit(s[i])) {
        if (++int_digits > 12u) {
            return RC_ERR_SYNTAX;
        }
        int_part = int_part * 10u + (uint64_t)(s[i] - '0');
        ++i;
    }
    uint64_t frac = 0;
    unsigned frac_digits = 0;
    bool round_up = false;
    if (s[i] == '.') {
        ++i;
        while (rc_is_digit(s[i])) {
            if (frac_digits < decimals) {
                frac = frac * 10u + (uint64_t)(s[i] - '0');
            } else if (frac_digits == decimals) {
                round_up = s[i] >= '5';
            }
            ++frac_digits;
            if (frac_digits > 30u) {
                return RC_ERR_SYNTAX;
            }
            ++i;
        }
    }
    if (s[i] != '\0' || (int_digits == 0u && frac_digits == 0u)) {
        return RC_ERR_SYNTAX;
    }
    if (int_digits + decimals > 18u) {
        return RC_ERR_SYNTAX; /* the result would reach 10^18 (int64 ends at 9.2 * 10^18) */
    }
    for (unsigned k = frac_digits; k < decimals; ++k) {
        frac *= 10u;
    }
    uint64_t scale = 1;
    for (unsigned k = 0; k < decimals; ++k) {
        scale *= 10u;
    }
    uint64_t v = int_part * scale + frac + (round_up ? 1u : 0u);
    *out = neg ? -(int64_t)v : (int64_t)v;
    return RC_OK;
}

int rc_parse_int(const char *s, int64_t lo, int64_t hi, int64_t *out)
{
    int64_t v;
    size_t i = 0;
    if (s == NULL) {
        return RC_ERR_SYNTAX;
    }
    while (s[i] != '\0') {
        if (s[i] == '.') {
            return RC_ERR_SYNTAX;
        }
        ++i;
    }
    int rc = rc_parse_fixed(s, 0u, &v);
    if (rc != RC_OK) {
        return rc;
    }
    if (v < lo || v > hi) {
        return RC_ERR_RANGE;
    }
    *out = v;
    return RC_OK;
}

bool rc_str_eq(const char *a, const char *b)
{
    size_t i = 0;
    while (a[i] != '\0' && a[i] == b[i]) {
        ++i;
    }
    return a[i] == b[i];
}
