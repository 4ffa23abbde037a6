/* Fuzz harness: end-to-end protection (firmware/src/rc_e2e.c) against the definition in
 * protocol/README.md, implemented here independently (table-driven CRC-8/AUTOSAR, the counter
 * rules as a small state machine).
 *
 * Input: the receiver's max_delta, then frames: data id, length (0..15), an expected length,
 * a mode byte, payload bytes.
 *
 * Invariants: rc_e2e_crc8 is CRC-8/AUTOSAR (check value 0xDF); rc_e2e_crc covers the data id, a
 * zero CRC byte and the rest of the payload; protect then check passes, keeps the high nibble of
 * byte 1 and every other byte, and any single flipped bit is then caught; rc_e2e_rx_check
 * returns what the definition says and changes the receiver exactly as it says (length and CRC
 * failures not at all).
 */
#include "fuzz_common.h"
#include "rc_e2e.h"

static uint8_t ref_table[256];

static void ref_init(void)
{
    static bool done = false;
    if (done) {
        return;
    }
    for (unsigned i = 0; i < 256u; ++i) {
        unsigned r = i;
        for (int b = 0; b < 8; ++b) {
            r = (r & 0x80u) != 0u ? ((r << 1) ^ 0x2Fu) & 0xFFu : (r << 1) & 0xFFu;
        }
        ref_table[i] = (uint8_t)r;
    }
    done = true;
}

static uint8_t ref_crc8(const uint8_t *d, size_t n)
{
    uint8_t r = 0xFFu;
    for (size_t i = 0; i < n; ++i) {
        r = ref_table[r ^ d[i]];
    }
    return (uint8_t)(r ^ 0xFFu);
}

static uint8_t ref_e2e_crc(uint8_t data_id, const uint8_t *p, uint8_t len)
{
    uint8_t buf[9];
    buf[0] = data_id;
    buf[1] = 0u;
    memcpy(buf + 2, p + 1, (size_t)len - 1u);
    return ref_crc8(buf, (size_t)len + 1u);
}

typedef struct {
    bool synced;
    bool fresh;
    uint8_t last;
    uint8_t max_delta;
} ref_rx_t;

static int ref_rx(ref_rx_t *m, uint8_t data_id, const uint8_t *p, uint8_t len, uint8_t expected)
{
    if (data_id == 0u || expected < 2u || expected > 8u) {
        return RC_E2E_ERR_ARG;
    }
    if (len != expected) {
        return RC_E2E_ERR_LEN;
    }
    if (p[0] != ref_e2e_crc(data_id, p, len)) {
        return RC_E2E_ERR_CRC;
    }
    uint8_t c = p[1] & 15u;
    if (!m->synced) {
        m->synced = true;
        m->fresh = false;
        m->last = c;
        return RC_E2E_OK;
    }
    uint8_t delta = (uint8_t)((c - m->last) & 15u);
    if (delta == 0u) {
        return RC_E2E_ERR_REPEATED;
    }
    m->last = c;
    m->fresh = delta <= m->max_delta;
    return m->fresh ? RC_E2E_OK : RC_E2E_ERR_SEQUENCE;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ref_init();
    static const uint8_t check[] = "123456789";
    FZ_CHECK(rc_e2e_crc8(check, 9) == 0xDFu && ref_crc8(check, 9) == 0xDFu, "check value");
    fz_in_t in = {data, size};
    uint8_t max_delta = (uint8_t)(fz_u8(&in) & 15u);
    rc_e2e_rx_t rx;
    int rc = rc_e2e_rx_init(&rx, max_delta);
    FZ_CHECK((rc == RC_E2E_OK) == (max_delta >= 1u && max_delta <= RC_E2E_MAX_DELTA_LIMIT),
             "init with max_delta %u: %d", (unsigned)max_delta, rc);
    if (rc != RC_E2E_OK) {
        return 0;
    }
    ref_rx_t m = {false, false, 0u, max_delta};
    while (fz_more(&in)) {
        uint8_t data_id = fz_u8(&in);
        uint8_t len = (uint8_t)(fz_u8(&in) & 15u);
        uint8_t expected = (uint8_t)(fz_u8(&in) & 15u);
        uint8_t mode = fz_u8(&in);
        uint8_t p[16] = {0};
        (void)fz_bytes(&in, p, len);
        FZ_CHECK(rc_e2e_crc8(p, len) == ref_crc8(p, len), "crc8 of %u bytes", (unsigned)len);
        bool len_ok = len >= 2u && len <= 8u;
        FZ_CHECK(rc_e2e_crc(data_id, p, len) == (len_ok ? ref_e2e_crc(data_id, p, len) : 0u),
                 "e2e crc id 0x%02X len %u", (unsigned)data_id, (unsigned)len);
        if ((mode & 1u) != 0u && len_ok && data_id != 0u) {
            /* protect: counter in, CRC valid, nothing else touched, every 1-bit error caught */
            uint8_t q[8];
            memcpy(q, p, len);
            FZ_CHECK(rc_e2e_protect(data_id, q, len, mode >> 1) == RC_E2E_OK, "protect");
            FZ_CHECK(rc_e2e_counter(q) == ((mode >> 1) & 15u), "counter");
            FZ_CHECK((q[1] & 0xF0u) == (p[1] & 0xF0u) && memcmp(q + 2, p + 2, len - 2u) == 0,
                     "protect changed the signals");
            FZ_CHECK(rc_e2e_check(data_id, q, len, len) == RC_E2E_OK, "check after protect");
            unsigned bit = (unsigned)fz_u8(&in) % (8u * len);
            q[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
            FZ_CHECK(rc_e2e_check(data_id, q, len, len) == RC_E2E_ERR_CRC, "bit %u flip missed",
                     bit);
            q[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
            memcpy(p, q, len); /* and the receiver sees the protected frame */
        }
        rc_e2e_rx_t before = rx;
        int got = rc_e2e_rx_check(&rx, data_id, p, len, expected);
        int want = ref_rx(&m, data_id, p, len, expected);
        FZ_CHECK(got == want, "rx_check %d, definition %d (id 0x%02X len %u/%u)", got, want,
                 (unsigned)data_id, (unsigned)len, (unsigned)expected);
        if (got == RC_E2E_ERR_ARG || got == RC_E2E_ERR_LEN || got == RC_E2E_ERR_CRC) {
            FZ_CHECK(memcmp(&before, &rx, sizeof rx) == 0, "a failed frame moved the state");
        }
        FZ_CHECK(rx.synced == m.synced && rx.fresh == m.fresh && (!m.synced || rx.last_counter == m.last),
                 "state synced %d/%d fresh %d/%d last %u/%u", rx.synced, m.synced, rx.fresh,
                 m.fresh, (unsigned)rx.last_counter, (unsigned)m.last);
        if ((mode & 0x80u) != 0u) {
            rc_e2e_rx_reset(&rx);
            m.synced = false;
            m.fresh = false;
        }
    }
    return 0;
}
