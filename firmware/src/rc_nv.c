/* ringclimb firmware core — non-volatile parameters in two banks (see rc_nv.h). */
#include "rc_nv.h"

#include "rc_crc16.h"

static const uint8_t rc_nv_magic[4] = {'R', 'C', 'N', 'V'};
static const uint8_t rc_nv_commit[RC_NV_COMMIT_LEN] = {'R', 'C', 'N', 'V', 'D', 'O', 'N', 'E'};

#define RC_NV_CHUNK 16u

bool rc_nv_seq_newer(uint32_t a, uint32_t b)
{
    return (uint32_t)(a - b - 1u) < 0x7FFFFFFFu;
}

static void rc_nv_put16(uint8_t *b, uint32_t v)
{
    b[0] = (uint8_t)(v & 0xFFu);
    b[1] = (uint8_t)((v >> 8) & 0xFFu);
}

static void rc_nv_put32(uint8_t *b, uint32_t v)
{
    rc_nv_put16(b, v & 0xFFFFu);
    rc_nv_put16(b + 2, v >> 16);
}

static uint32_t rc_nv_get16(const uint8_t *b)
{
    return (uint32_t)b[0] | ((uint32_t)b[1] << 8);
}

static uint32_t rc_nv_get32(const uint8_t *b)
{
    return rc_nv_get16(b) | (rc_nv_get16(b + 2) << 16);
}

static bool rc_nv_same(const uint8_t *a, const uint8_t *b, uint32_t n)
{
    for (uint32_t i = 0; i < n; ++i) {
        if (a[i] != b[i]) {
            return false;
        }
    }
    return true;
}

static bool rc_nv_erased(const uint8_t *a, uint32_t n)
{
    for (uint32_t i = 0; i < n; ++i) {
        if (a[i] != 0xFFu) {
            return false;
        }
    }
    return true;
}

int rc_nv_encode(uint32_t seq, const rc_params_t *p, uint8_t *buf, uint32_t cap)
{
    uint32_t n = (uint32_t)RC_PARAM_COUNT;
    uint32_t len = RC_NV_RECORD_LEN(n);
    if (cap < len) {
        return RC_NV_ERR_SIZE;
    }
    for (uint32_t i = 0; i < len; ++i) {
        buf[i] = 0xFFu;
    }
    for (uint32_t i = 0; i < 4u; ++i) {
        buf[i] = rc_nv_magic[i];
    }
    buf[4] = (uint8_t)RC_NV_VERSION;
    buf[5] = 0u;
    rc_nv_put16(buf + 6, n);
    rc_nv_put32(buf + 8, seq);
    uint8_t *e = buf + RC_NV_HEADER_LEN;
    for (int i = 0; i < (int)RC_PARAM_COUNT; ++i, e += RC_NV_ENTRY_LEN) {
        rc_nv_put16(e, rc_param_id(i));
        rc_nv_put32(e + 2, (uint32_t)p->v[i]);
    }
    uint32_t body = RC_NV_HEADER_LEN + RC_NV_ENTRY_LEN * n;
    rc_nv_put16(buf + body, rc_crc16(buf, body));
    for (uint32_t i = 0; i < RC_NV_COMMIT_LEN; ++i) {
        buf[len - RC_NV_COMMIT_LEN + i] = rc_nv_commit[i];
    }
    return (int)len;
}

/* BLANK when every byte of the bank is 0xFF, else BAD (or IO). */
static rc_nv_bank_t rc_nv_blank(const rc_nv_io_t *io, uint8_t bank)
{
    uint8_t b[RC_NV_CHUNK];
    for (uint32_t off = 0; off < io->bank_size; off += RC_NV_CHUNK) {
        uint32_t n = io->bank_size - off < RC_NV_CHUNK ? io->bank_size - off : RC_NV_CHUNK;
        if (io->read(io->ctx, bank, off, b, n) != 0) {
            return RC_NV_BANK_IO;
        }
        if (!rc_nv_erased(b, n)) {
            return RC_NV_BANK_BAD;
        }
    }
    return RC_NV_BANK_BLANK;
}

/* Decode one bank (the record is read piecewise: its length is the writer's, not ours). */
static rc_nv_bank_t rc_nv_scan(const rc_nv_io_t *io, uint8_t bank, uint32_t *seq,
                               rc_params_t *out)
{
    uint8_t h[RC_NV_HEADER_LEN];
    if (io->bank_size < RC_NV_RECORD_LEN(0)) {
        return RC_NV_BANK_BAD;
    }
    if (io->read(io->ctx, bank, 0, h, RC_NV_HEADER_LEN) != 0) {
        return RC_NV_BANK_IO;
    }
    if (!rc_nv_same(h, rc_nv_magic, 4u)) {
        return rc_nv_blank(io, bank);
    }
    uint32_t n = rc_nv_get16(h + 6);
    if (h[4] != (uint8_t)RC_NV_VERSION || h[5] != 0u ||
        n > (io->bank_size - RC_NV_RECORD_LEN(0)) / RC_NV_ENTRY_LEN ||
        RC_NV_RECORD_LEN(n) > io->bank_size) {
        return RC_NV_BANK_BAD;
    }
    uint32_t body = RC_NV_HEADER_LEN + RC_NV_ENTRY_LEN * n;
    uint8_t c[RC_NV_COMMIT_LEN];
    if (io->read(io->ctx, bank, RC_NV_RECORD_LEN(n) - RC_NV_COMMIT_LEN, c, RC_NV_COMMIT_LEN) !=
        0) {
        return RC_NV_BANK_IO;
    }
    if (!rc_nv_same(c, rc_nv_commit, RC_NV_COMMIT_LEN)) {
        return RC_NV_BANK_BAD;
    }
    uint16_t crc = rc_crc16(h, RC_NV_HEADER_LEN);
    rc_params_t trial;
    rc_params_defaults(&trial);
    for (uint32_t off = RC_NV_HEADER_LEN; off < body; off += RC_NV_ENTRY_LEN) {
        uint8_t e[RC_NV_ENTRY_LEN];
        if (io->read(io->ctx, bank, off, e, RC_NV_ENTRY_LEN) != 0) {
            return RC_NV_BANK_IO;
        }
        crc = rc_crc16_update(crc, e, RC_NV_ENTRY_LEN);
        int index = rc_param_find_id((uint16_t)rc_nv_get16(e));
        if (index >= 0) {
            trial.v[index] = (int32_t)rc_nv_get32(e + 2);
        }
    }
    uint8_t k[2];
    if (io->read(io->ctx, bank, body, k, 2u) != 0) {
        return RC_NV_BANK_IO;
    }
    if (rc_nv_get16(k) != crc || rc_params_check(&trial) != RC_OK) {
        return RC_NV_BANK_BAD;
    }
    *seq = rc_nv_get32(h + 8);
    *out = trial;
    return RC_NV_BANK_VALID;
}

int rc_nv_boot(rc_nv_t *nv, const rc_nv_io_t *io, rc_params_t *out)
{
    rc_params_t other;
    uint32_t seq0 = 0;
    uint32_t seq1 = 0;
    nv->io = io;
    nv->bank[0] = (uint8_t)rc_nv_scan(io, 0u, &seq0, out);
    nv->bank[1] = (uint8_t)rc_nv_scan(io, 1u, &seq1, &other);
    bool ok0 = nv->bank[0] == (uint8_t)RC_NV_BANK_VALID;
    bool ok1 = nv->bank[1] == (uint8_t)RC_NV_BANK_VALID;
    /* equal seqs (or 2^31 apart) never come from rc_nv_write: bank 0 is then taken */
    if (ok1 && (!ok0 || rc_nv_seq_newer(seq1, seq0))) {
        *out = other;
        nv->active = 1;
        nv->seq = seq1;
        return RC_OK;
    }
    if (ok0) {
        nv->active = 0;
        nv->seq = seq0;
        return RC_OK;
    }
    nv->active = -1;
    nv->seq = 0;
    rc_params_defaults(out);
    return nv->bank[0] == (uint8_t)RC_NV_BANK_BLANK && nv->bank[1] == (uint8_t)RC_NV_BANK_BLANK
               ? RC_NV_BLANK
               : RC_NV_ERR_NONE_VALID;
}

int rc_nv_write(rc_nv_t *nv, const rc_params_t *p)
{
    const rc_nv_io_t *io = nv->io;
    uint8_t bank = nv->active == 0 ? 1u : 0u;
    uint32_t seq = nv->seq + 1u;
    uint8_t rec[RC_NV_RECORD_MAX];
    if (rc_params_check(p) != RC_OK) {
        return RC_PARAM_ERR_RANGE;
    }
    int len = rc_nv_encode(seq, p, rec, (uint32_t)sizeof rec);
    if (len < 0 || (uint32_t)len > io->bank_size) {
        return RC_NV_ERR_SIZE;
    }
    uint32_t commit = (uint32_t)len - RC_NV_COMMIT_LEN;
    nv->bank[bank] = (uint8_t)RC_NV_BANK_BAD; /* from the first byte changed on */
    /* 1. retire: a bank holding an (older) record loses its magic before the erase starts */
    uint8_t first[8];
    if (io->read(io->ctx, bank, 0, first, 8u) != 0) {
        return RC_NV_ERR_IO;
    }
    if (!rc_nv_erased(first, 8u)) {
        static const uint8_t zeros[8] = {0};
        if (io->program(io->ctx, bank, 0, zeros, 8u) != 0) {
            return RC_NV_ERR_IO;
        }
    }
    /* 2. erase, 3. magic .. CRC, 4. the commit marker, each complete before the next */
    if (io->erase(io->ctx, bank) != 0 || io->program(io->ctx, bank, 0, rec, commit) != 0 ||
        io->program(io->ctx, bank, commit, rec + commit, RC_NV_COMMIT_LEN) != 0) {
        return RC_NV_ERR_IO;
    }
    /* 5. verify: the bank must decode to exactly this set and seq */
    rc_params_t back;
    uint32_t back_seq = 0;
    rc_nv_bank_t st = rc_nv_scan(io, bank, &back_seq, &back);
    if (st != RC_NV_BANK_VALID || back_seq != seq) {
        return st == RC_NV_BANK_IO ? RC_NV_ERR_IO : RC_NV_ERR_VERIFY;
    }
    for (int i = 0; i < (int)RC_PARAM_COUNT; ++i) {
        if (back.v[i] != p->v[i]) {
            return RC_NV_ERR_VERIFY;
        }
    }
    nv->bank[bank] = (uint8_t)RC_NV_BANK_VALID;
    nv->active = (int8_t)bank;
    nv->seq = seq;
    return RC_OK;
}
