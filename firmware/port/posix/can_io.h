/* CAN access for the POSIX port: a socketcand rawmode client over TCP, or a SocketCAN raw socket.
 * Non-blocking; the caller polls can_io_fd() and calls can_io_read() when it is readable.
 * socketcand: frames sent with can_io_send() are collected and written with one send() by
 * can_io_flush(), which the caller runs before it waits again (a control step's outputs then
 * leave in one TCP segment instead of one per frame). */
#ifndef CAN_IO_H
#define CAN_IO_H

#include <stdbool.h>
#include <stdint.h>

#include "sc_proto.h"

#define CAN_IO_TXBUF 4096 /* socketcand: bytes of '< send ... >' elements held until a flush */

typedef enum { CAN_IO_SOCKETCAND, CAN_IO_SOCKETCAN } can_io_kind_t;

typedef void (*can_io_rx_fn)(void *ctx, uint32_t id, const uint8_t *data, uint8_t len);

typedef struct {
    can_io_kind_t kind;
    char host[128];
    int port;
    char bus[64];    /* socketcand bus name, or SocketCAN interface */
    int fd;          /* -1 while disconnected */
    bool ready;      /* socketcand: handshake done */
    int stage;       /* socketcand handshake stage */
    sc_scanner_t scan;
    uint64_t retry_at_ms;
    uint64_t warn_at_ms; /* the next "unreachable" warning while the bus stays down */
    uint32_t reconnects;
    uint32_t malformed; /* elements from the server we could not parse */
    uint32_t dropped_tx; /* frames not sent because the bus was down */
    char txbuf[CAN_IO_TXBUF];
    size_t txlen;
    uint32_t txframes; /* frames in txbuf */
    can_io_rx_fn rx;
    void *rx_ctx;
} can_io_t;

/* Parse "socketcand:HOST:PORT:BUS" or "socketcan:IFACE"; 0 or -1 with a message in err. */
int can_io_parse(can_io_t *io, const char *spec, char *err, unsigned errlen);

/* Connect if due (call often); returns the fd to poll or -1. */
int can_io_service(can_io_t *io, uint64_t now_ms);

/* Read what is available and dispatch frames; handles disconnects (reconnect later). */
void can_io_read(can_io_t *io, uint64_t now_ms);

int can_io_send(can_io_t *io, uint32_t id, const uint8_t *data, uint8_t len);

/* Write the frames collected since the last flush (socketcand; nothing to do for SocketCAN).
 * 0, or -1 when the write failed (the connection is dropped and the frames counted). */
int can_io_flush(can_io_t *io);

bool can_io_up(const can_io_t *io);

#endif
