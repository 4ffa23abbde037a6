/* ringclimb — non-volatile parameters over a simulated flash (see rc_batch_nv.h). */
#include "rc_batch_nv.h"

typedef struct {
    uint8_t *mem; /* NULL: read-only boot */
    const uint8_t *rmem;
    uint32_t bank_size;
    int32_t budget; /* < 0: unlimited */
    int32_t used;
} rc_nvsim_t;

static bool rc_nvsim_byte(rc_nvsim_t *s)
{
    if (s->budget == 0) {
        return false; /* the power is gone */
    }
    if (s->budget > 0) {
        s->budget--;
    }
    s->used++;
    return true;
}

static int rc_nvsim_erase(void *ctx, uint8_t bank)
{
    rc_nvsim_t *s = ctx;
    if (s->mem == NULL || bank > 1u) {
        return -1;
    }
    uint8_t *b = s->mem + (uint32_t)bank * s->bank_size;
    for (uint32_t i = 0; i < s->bank_size; ++i) {
        if (!rc_nvsim_byte(s)) {
            return -1;
        }
        b[i] = 0xFFu;
    }
    return 0;
}

static int rc_nvsim_program(void *ctx, uint8_t bank, uint32_t off, const uint8_t *data,
                            uint32_t len)
{
    rc_nvsim_t *s = ctx;
    if (s->mem == NULL || bank > 1u || off > s->bank_size || len > s->bank_size - off) {
        return -1;
    }
    uint8_t *b = s->mem + (uint32_t)bank * s->bank_size + off;
    for (uint32_t i = 0; i < len; ++i) {
        if (!rc_nvsim_byte(s)) {
            return -1;
        }
        b[i] = (uint8_t)(b[i] & data[i]);
    }
    return 0;
}

static int rc_nvsim_read(void *ctx, uint8_t bank, uint32_t off, uint8_t *data, uint32_t len)
{
    rc_nvsim_t *s = ctx;
    if (s->budget == 0 || bank > 1u || off > s->bank_size || len > s->bank_size - off) {
        return -1;
    }
    const uint8_t *b = s->rmem + (uint32_t)bank * s->bank_size + off;
    for (uint32_t i = 0; i < len; ++i) {
        data[i] = b[i];
    }
    return 0;
}

static void rc_nvsim_io(rc_nvsim_t *s, rc_nv_io_t *io)
{
    io->ctx = s;
    io->bank_size = s->bank_size;
    io->erase = rc_nvsim_erase;
    io->program = rc_nvsim_program;
    io->read = rc_nvsim_read;
}

static void rc_batch_nv_values(rc_params_t *p, const int32_t *values)
{
    for (int i = 0; i < (int)RC_PARAM_COUNT; ++i) {
        p->v[i] = values[i];
    }
}

int rc_batch_nv_boot(const uint8_t *mem, uint32_t bank_size, int32_t *values, int32_t *info,
                     uint32_t *seq)
{
    rc_nvsim_t s = {NULL, mem, bank_size, -1, 0};
    rc_nv_io_t io;
    rc_nvsim_io(&s, &io);
    rc_nv_t nv;
    rc_params_t p;
    int rc = rc_nv_boot(&nv, &io, &p);
    for (int i = 0; i < (int)RC_PARAM_COUNT; ++i) {
        values[i] = p.v[i];
    }
    info[0] = rc;
    info[1] = nv.active;
    info[2] = nv.bank[0];
    info[3] = nv.bank[1];
    *seq = nv.seq;
    return rc;
}

int rc_batch_nv_write(uint8_t *mem, uint32_t bank_size, const int32_t *values, int32_t budget,
                      int32_t *used)
{
    rc_nvsim_t s = {mem, mem, bank_size, -1, 0};
    rc_nv_io_t io;
    rc_nvsim_io(&s, &io);
    rc_nv_t nv;
    rc_params_t p;
    (void)rc_nv_boot(&nv, &io, &p);
    rc_batch_nv_values(&p, values);
    s.budget = budget;
    int rc = rc_nv_write(&nv, &p);
    *used = s.used;
    return rc;
}

int rc_batch_nv_encode(uint32_t seq, const int32_t *values, uint8_t *buf, uint32_t cap)
{
    rc_params_t p;
    rc_batch_nv_values(&p, values);
    return rc_nv_encode(seq, &p, buf, cap);
}

int rc_batch_nv_table(int32_t *ids, int32_t *def, int32_t *min, int32_t *max)
{
    for (int i = 0; i < (int)RC_PARAM_COUNT; ++i) {
        const rc_param_def_t *d = rc_param_def(i);
        ids[i] = rc_param_id(i);
        def[i] = d->def;
        min[i] = d->min;
        max[i] = d->max;
    }
    return (int)RC_PARAM_COUNT;
}
