/* ringclimb fuzz harnesses — shared helpers: a reader over the fuzzer's input and an invariant
 * check that aborts (libFuzzer then saves the input as a crash artifact).
 *
 * Harnesses are hosted C (libc is fine here); the code under test is built exactly as in the
 * firmware, with address and undefined-behaviour sanitizers and libFuzzer's coverage. */
#ifndef FUZZ_COMMON_H
#define FUZZ_COMMON_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The input, consumed from the front; reads past the end give zeros. */
typedef struct {
    const uint8_t *p;
    size_t n;
} fz_in_t;

static inline bool fz_more(const fz_in_t *in)
{
    return in->n > 0u;
}

static inline uint8_t fz_u8(fz_in_t *in)
{
    if (in->n == 0u) {
        return 0u;
    }
    uint8_t b = *in->p++;
    in->n--;
    return b;
}

static inline uint16_t fz_u16(fz_in_t *in)
{
    uint16_t lo = fz_u8(in);
    return (uint16_t)(lo | (uint16_t)(fz_u8(in) << 8));
}

static inline uint32_t fz_u32(fz_in_t *in)
{
    uint32_t lo = fz_u16(in);
    return lo | ((uint32_t)fz_u16(in) << 16);
}

/* Copy up to cap bytes into dst; returns how many were available. */
static inline size_t fz_bytes(fz_in_t *in, uint8_t *dst, size_t cap)
{
    size_t k = in->n < cap ? in->n : cap;
    memcpy(dst, in->p, k);
    in->p += k;
    in->n -= k;
    return k;
}

#define FZ_CHECK(cond, ...)                                                                    \
    do {                                                                                       \
        if (!(cond)) {                                                                         \
            fprintf(stderr, "\ninvariant violated: %s (%s:%d)\n  ", #cond, __FILE__, __LINE__); \
            fprintf(stderr, __VA_ARGS__);                                                      \
            fprintf(stderr, "\n");                                                             \
            fflush(stderr);                                                                    \
            abort();                                                                           \
        }                                                                                      \
    } while (0)

#endif
