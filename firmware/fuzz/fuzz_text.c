/* Fuzz harness: the console's text helpers (firmware/src/rc_text.c).
 *
 * Differential: rc_parse_fixed / rc_parse_int against a 128-bit reference of the documented
 * grammar, rc_text_int / rc_text_hex / rc_text_fixed against snprintf, rc_str_eq against strcmp,
 * and every append against the bounded-buffer contract (the text is the expected text cut at
 * RC_TEXT_CAP - 1 bytes, `truncated` says so, always NUL-terminated).
 *
 * Input: op, argument byte, 8 value bytes, prefix length, then the string (up to the first NUL).
 */
#include <inttypes.h>

#include "fuzz_common.h"
#include "rc_text.h"

typedef __int128 i128;

static const i128 k_int64_max = (i128)INT64_MAX;

/* The grammar of rc_text.h: [+-]digits[.digits], at most 12 integer digits (and 18 - decimals),
 * at most 30 fraction digits, at least one digit; value * 10^decimals rounded half away from
 * zero. */
static bool ref_parse_fixed(const char *s, unsigned decimals, i128 *out)
{
    if (decimals > 9u) {
        return false;
    }
    size_t i = 0;
    bool neg = false;
    if (s[i] == '+' || s[i] == '-') {
        neg = s[i] == '-';
        ++i;
    }
    i128 ip = 0;
    unsigned nd = 0;
    while (s[i] >= '0' && s[i] <= '9') {
        if (++nd > 12u) {
            return false;
        }
        ip = ip * 10 + (s[i] - '0');
        ++i;
    }
    i128 fr = 0;
    unsigned nf = 0;
    int next = 0;
    if (s[i] == '.') {
        ++i;
        while (s[i] >= '0' && s[i] <= '9') {
            if (nf < decimals) {
                fr = fr * 10 + (s[i] - '0');
            } else if (nf == decimals) {
                next = s[i] - '0';
            }
            if (++nf > 30u) {
                return false;
            }
            ++i;
        }
    }
    if (s[i] != '\0' || (nd == 0u && nf == 0u) || nd + decimals > 18u) {
        return false;
    }
    for (unsigned k = nf; k < decimals; ++k) {
        fr *= 10;
    }
    i128 scale = 1;
    for (unsigned k = 0; k < decimals; ++k) {
        scale *= 10;
    }
    i128 v = ip * scale + fr + (next >= 5 ? 1 : 0);
    *out = neg ? -v : v;
    return true;
}

/* Expected contents of a text buffer after appending `add` to `prefix`. */
static void check_append(const rc_text_t *t, const char *prefix, const char *add)
{
    char want[2048]; /* a prefix (< RC_TEXT_CAP) and a string (< 1024) */
    int n = snprintf(want, sizeof want, "%s%s", prefix, add);
    FZ_CHECK(n >= 0 && (size_t)n < sizeof want, "reference overflow");
    size_t total = (size_t)n;
    size_t keep = total < RC_TEXT_CAP - 1u ? total : RC_TEXT_CAP - 1u;
    FZ_CHECK(t->len == keep, "len %zu, expected %zu (total %zu)", t->len, keep, total);
    FZ_CHECK(t->truncated == (total > RC_TEXT_CAP - 1u), "truncated=%d total=%zu", t->truncated,
             total);
    FZ_CHECK(memcmp(t->data, want, keep) == 0, "text '%.*s' != '%.*s'", (int)keep, t->data,
             (int)keep, want);
    FZ_CHECK(t->data[t->len] == '\0', "not NUL-terminated");
}

static void fixed_ref_text(char *buf, size_t cap, int64_t v, unsigned decimals)
{
    uint64_t u = v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
    uint64_t scale = 1;
    for (unsigned i = 0; i < decimals; ++i) {
        scale *= 10u;
    }
    if (decimals == 0u) {
        snprintf(buf, cap, "%s%" PRIu64, v < 0 ? "-" : "", u);
    } else {
        snprintf(buf, cap, "%s%" PRIu64 ".%0*" PRIu64, v < 0 ? "-" : "", u / scale, (int)decimals,
                 u % scale);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in_t in = {data, size};
    uint8_t op = fz_u8(&in);
    uint8_t arg = fz_u8(&in);
    uint64_t raw = (uint64_t)fz_u32(&in) | ((uint64_t)fz_u32(&in) << 32);
    int64_t v;
    memcpy(&v, &raw, sizeof v);
    size_t plen = fz_u8(&in) * 2u; /* prefix already in the buffer: 0..510 bytes */
    char s[1024];
    size_t n = fz_bytes(&in, (uint8_t *)s, sizeof s - 1u);
    s[n] = '\0';
    char prefix[RC_TEXT_CAP];
    memset(prefix, 'p', plen);
    prefix[plen] = '\0';

    rc_text_t t;
    rc_text_clear(&t);
    FZ_CHECK(t.len == 0u && !t.truncated && t.data[0] == '\0', "clear");
    rc_text_str(&t, prefix);
    check_append(&t, "", prefix);

    char want[128];
    switch (op % 7u) {
    case 0: { /* rc_parse_fixed */
        unsigned decimals = arg % 12u;
        int64_t got = 0x5A5A5A5A5A5A5A5ALL;
        int rc = rc_parse_fixed(s, decimals, &got);
        i128 ref = 0;
        bool ok = ref_parse_fixed(s, decimals, &ref);
        if (ok && ref <= k_int64_max && ref >= -k_int64_max) {
            FZ_CHECK(rc == RC_OK, "'%s' d=%u: rc %d, expected ok", s, decimals, rc);
            FZ_CHECK((i128)got == ref, "'%s' d=%u: %" PRId64 " != %" PRId64, s, decimals, got,
                     (int64_t)ref);
        } else {
            /* outside the grammar, or a value that does not fit int64: refused, *out untouched */
            FZ_CHECK(rc == RC_ERR_SYNTAX, "'%s' d=%u: rc %d (value %s int64), expected syntax", s,
                     decimals, rc, ok ? "outside" : "-");
            FZ_CHECK(got == 0x5A5A5A5A5A5A5A5ALL, "'%s': output written on error", s);
        }
        break;
    }
    case 1: { /* rc_parse_int */
        int64_t lo = (int64_t)(int32_t)(uint32_t)raw;
        int64_t hi = (int64_t)(int32_t)(uint32_t)(raw >> 32);
        int64_t got = 0x5A5A5A5A5A5A5A5ALL;
        int rc = rc_parse_int(s, lo, hi, &got);
        i128 ref = 0;
        bool ok = strchr(s, '.') == NULL && ref_parse_fixed(s, 0u, &ref);
        if (!ok) {
            FZ_CHECK(rc == RC_ERR_SYNTAX, "'%s': rc %d, expected syntax", s, rc);
        } else if (ref < lo || ref > hi) {
            FZ_CHECK(rc == RC_ERR_RANGE, "'%s' [%" PRId64 ",%" PRId64 "]: rc %d, expected range",
                     s, lo, hi, rc);
        } else {
            FZ_CHECK(rc == RC_OK && (i128)got == ref, "'%s': rc %d value %" PRId64, s, rc, got);
        }
        if (rc != RC_OK) {
            FZ_CHECK(got == 0x5A5A5A5A5A5A5A5ALL, "'%s': output written on error", s);
        }
        break;
    }
    case 2: /* rc_text_int */
        rc_text_int(&t, v);
        snprintf(want, sizeof want, "%" PRId64, v);
        check_append(&t, prefix, want);
        break;
    case 3: { /* rc_text_hex, 0..12 digits: the low digits of the value, zero-padded */
        unsigned digits = arg % 13u;
        uint32_t x = (uint32_t)raw;
        rc_text_hex(&t, x, digits);
        char full[16];
        snprintf(full, sizeof full, "%012" PRIX32, x);
        check_append(&t, prefix, full + 12u - digits);
        break;
    }
    case 4: { /* rc_text_fixed, 0..18 decimals, and its round trip through rc_parse_fixed */
        unsigned decimals = arg % 19u;
        rc_text_fixed(&t, v, decimals);
        fixed_ref_text(want, sizeof want, v, decimals);
        check_append(&t, prefix, want);
        int64_t back;
        if (decimals <= 9u && rc_parse_fixed(want, decimals, &back) == RC_OK) {
            FZ_CHECK(back == v, "'%s' parsed back as %" PRId64, want, back);
        }
        break;
    }
    case 5: /* rc_text_str */
        rc_text_str(&t, s);
        check_append(&t, prefix, s);
        break;
    default: { /* rc_str_eq: the string split at its first space */
        char *sp = strchr(s, ' ');
        const char *b = "";
        if (sp != NULL) {
            *sp = '\0';
            b = sp + 1;
        }
        FZ_CHECK(rc_str_eq(s, b) == (strcmp(s, b) == 0), "rc_str_eq('%s', '%s')", s, b);
        break;
    }
    }
    return 0;
}
