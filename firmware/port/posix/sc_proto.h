/* socketcand rawmode protocol, client side: a bounded element scanner and strict parsers.
 * Pure functions over caller-owned buffers (fuzzed in isolation).
 *
 * Elements are "< ... >".  From the server: "< hi >", "< ok >", "< error TEXT >",
 * "< frame ID SECS.USECS DATA >" (ID 1-8 hex digits, DATA 0-16 hex digits, even).
 * To the server: "< open BUS >", "< rawmode >", "< send ID LEN B0 ... >".
 */
#ifndef SC_PROTO_H
#define SC_PROTO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define SC_ELEM_MAX 96 /* longest element we accept, '<' to '>' inclusive */

typedef enum {
    SC_NONE = 0,   /* no complete element yet */
    SC_HI,
    SC_OK,
    SC_ERROR,
    SC_FRAME,
    SC_UNKNOWN,    /* well-formed element of a kind we do not use */
    SC_MALFORMED,  /* bad syntax, overlong, bad hex, bad length */
} sc_kind_t;

typedef struct {
    uint32_t id;
    bool extended;
    uint8_t len;
    uint8_t data[8];
} sc_frame_t;

typedef struct {
    char elem[SC_ELEM_MAX + 1];
    size_t len;
    bool in_elem;
    bool overflow;
} sc_scanner_t;

void sc_scanner_init(sc_scanner_t *s);

/* Feed one byte; returns SC_NONE until an element closes, then its kind (frame in *out). */
sc_kind_t sc_scanner_byte(sc_scanner_t *s, uint8_t b, sc_frame_t *out);

/* Parse one complete element text (including the angle brackets). */
sc_kind_t sc_parse_element(const char *elem, size_t len, sc_frame_t *out);

/* Format "< send ID LEN B0 ... >" into buf (>= 64 bytes); returns its length or -1. */
int sc_format_send(const sc_frame_t *f, char *buf, size_t cap);

#endif
