/* Fuzz harness: the POSIX port's bus client (firmware/port/posix/can_io.c) with a node behind
 * it, wired as firmware/port/posix/main.c wires them (frames in: can_io_read -> rc_sim_io_rx,
 * the simulation I/O frames to the node's I/O and every other frame to rc_node_rx;
 * frames out: rc_node -> can_io_send; time: can_io_service and rc_node_step).
 *
 * socketcand (mode bit 0 clear): the harness is the hub.  It listens on 127.0.0.1, can_io_service
 * connects to it as it connects to the real hub, and the harness then sends what the input says:
 * raw byte chunks, well-formed elements (hi, ok, error, frame), or a hang-up.
 * SocketCAN (mode bit 0 set): the kernel here has no CAN, so the socket is one end of a
 * SOCK_SEQPACKET pair handed to can_io as its connected fd; the input is struct can_frame
 * records, of the right size or not, with any flags and DLC.
 * Mode bit 1: node 2 instead of node 1.
 *
 * Invariants: frames reach the node only once the handshake is done, standard ids only, DLC <= 8;
 * what the client writes is "< open BUS >", then "< rawmode >" after the server's ok, then only
 * well-formed "< send ID LEN B0 .. >" elements (SocketCAN: whole can_frames, DLC <= 8, standard
 * ids); the client's counters (malformed, dropped_tx, reconnects) and the node's rejected-frame
 * counter only grow; a lost connection is retried, not used.
 */
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <linux/can.h>

#include "can_io.h"
#include "fuzz_common.h"
#include "rc_node.h"
#include "rc_sim_io.h"

#define FZ_BUS "ringclimb"

static struct {
    int listener;
    int port;
    can_io_t io;
    rc_node_t node;
    rc_sim_io_t sim;
    rc_io_port_t io_port;
    rc_hal_t hal;
    bool socketcan;
    int peer;        /* the harness's end of the connection, -1 if none */
    uint64_t now_ms;
    /* what the client wrote on the current connection */
    char out[256];
    size_t out_len;
    bool out_in;
    int out_stage; /* 0: expect open, 1: expect rawmode, 2: sends */
    bool listening;
} g;

static void fz_listen(void)
{
    if (g.listening) {
        return;
    }
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    FZ_CHECK(fd >= 0, "socket: %s", strerror(errno));
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    FZ_CHECK(bind(fd, (struct sockaddr *)&a, sizeof a) == 0, "bind: %s", strerror(errno));
    FZ_CHECK(listen(fd, 8) == 0, "listen: %s", strerror(errno));
    socklen_t al = sizeof a;
    FZ_CHECK(getsockname(fd, (struct sockaddr *)&a, &al) == 0, "getsockname");
    g.listener = fd;
    g.listening = true;
    g.port = ntohs(a.sin_port);
}

/* Close our end with a reset (no TIME_WAIT left behind by millions of connections). */
static void fz_hang_up(void)
{
    if (g.peer < 0) {
        return;
    }
    if (!g.socketcan) {
        struct linger l = {1, 0};
        (void)setsockopt(g.peer, SOL_SOCKET, SO_LINGER, &l, sizeof l);
    }
    close(g.peer);
    g.peer = -1;
}

static void fz_new_connection(int fd)
{
    g.peer = fd;
    g.out_len = 0;
    g.out_in = false;
    g.out_stage = 0;
}

static void fz_check_element(const char *e, size_t n)
{
    char text[256];
    memcpy(text, e, n);
    text[n] = '\0';
    if (g.out_stage == 0) {
        FZ_CHECK(strcmp(text, "< open " FZ_BUS " >") == 0, "first element '%s'", text);
        g.out_stage = 1;
        return;
    }
    if (g.out_stage == 1) {
        FZ_CHECK(strcmp(text, "< rawmode >") == 0, "second element '%s'", text);
        g.out_stage = 2;
        return;
    }
    unsigned id = 0, len = 0;
    int used = 0;
    FZ_CHECK(sscanf(text, "< send %3x %u%n", &id, &len, &used) == 2 && used == 12,
             "element '%s'", text);
    FZ_CHECK(id <= 0x7FFu && len <= 8u, "'%s'", text);
    const char *p = text + used;
    for (unsigned i = 0; i < len; ++i) {
        unsigned b;
        int u = 0;
        FZ_CHECK(sscanf(p, " %2x%n", &b, &u) == 1 && u == 3, "'%s' byte %u", text, i);
        p += u;
    }
    FZ_CHECK(strcmp(p, " >") == 0, "'%s'", text);
}

/* Read and check everything the client wrote. */
static void fz_drain(void)
{
    if (g.peer < 0) {
        return;
    }
    uint8_t buf[4096];
    for (;;) {
        ssize_t n = recv(g.peer, buf, sizeof buf, MSG_DONTWAIT);
        if (n <= 0) {
            return;
        }
        if (g.socketcan) {
            struct can_frame fr;
            FZ_CHECK(n == (ssize_t)sizeof fr, "a write of %zd bytes", n);
            memcpy(&fr, buf, sizeof fr);
            FZ_CHECK(fr.can_id <= 0x7FFu && fr.can_dlc <= 8u, "sent id 0x%X dlc %u",
                     (unsigned)fr.can_id, (unsigned)fr.can_dlc);
            continue;
        }
        for (ssize_t i = 0; i < n; ++i) {
            char c = (char)buf[i];
            if (!g.out_in) {
                FZ_CHECK(c == '<', "client wrote 0x%02X between elements", (unsigned)buf[i]);
                g.out_in = true;
                g.out_len = 0;
            }
            FZ_CHECK(g.out_len < sizeof g.out, "client element too long");
            g.out[g.out_len++] = c;
            if (c == '>') {
                g.out_in = false;
                fz_check_element(g.out, g.out_len);
            }
        }
    }
}

static void fz_rx(void *ctx, uint32_t id, const uint8_t *data, uint8_t len)
{
    (void)ctx;
    FZ_CHECK(can_io_up(&g.io), "a frame delivered before the bus was up");
    FZ_CHECK(id <= 0x7FFu && len <= 8u, "delivered id 0x%X len %u", (unsigned)id,
             (unsigned)len);
    uint8_t *copy = malloc(len > 0u ? len : 1u); /* exactly len bytes: ASan sees overreads */
    FZ_CHECK(copy != NULL, "malloc");
    memcpy(copy, data, len);
    uint32_t rejected = g.node.bus.rx_rejected;
    rc_sim_io_rx(&g.sim, id, copy, len);
    FZ_CHECK(g.node.bus.rx_rejected >= rejected, "rx_rejected went down");
    free(copy);
}

static int fz_can_send(void *ctx, uint32_t id, const uint8_t *data, uint8_t len)
{
    (void)ctx;
    return can_io_send(&g.io, id, data, len);
}

static void fz_send(const void *p, size_t n)
{
    if (g.peer >= 0 && n > 0u) {
        (void)send(g.peer, p, n, MSG_DONTWAIT | MSG_NOSIGNAL);
    }
}

/* Time passes: connect if due (accepting as the hub), run the node. */
static void fz_service(void)
{
    int fd = can_io_service(&g.io, g.now_ms);
    if (!g.socketcan && fd >= 0 && g.peer < 0) {
        int s = accept(g.listener, NULL, NULL);
        FZ_CHECK(s >= 0, "accept: %s", strerror(errno));
        fz_new_connection(s);
    }
    rc_node_step(&g.node, (uint32_t)g.now_ms);
}

/* The client gave the connection up: the hub side closes too. */
static void fz_check_dropped(void)
{
    if (g.io.fd < 0 && g.peer >= 0) {
        fz_drain(); /* what it wrote before it gave up */
        fz_hang_up();
        FZ_CHECK(!g.io.ready, "a dropped bus still up");
        FZ_CHECK(g.io.retry_at_ms > g.now_ms, "a dropped bus is retried at once (at %llu, now %llu)",
                 (unsigned long long)g.io.retry_at_ms, (unsigned long long)g.now_ms);
    }
}

static void fz_read(void)
{
    can_io_read(&g.io, g.now_ms);
}

static void fz_element(fz_in_t *in, uint8_t op)
{
    char text[96];
    int n;
    switch ((op >> 2) % 5u) {
    case 0:
        n = snprintf(text, sizeof text, "< hi >");
        break;
    case 1:
        n = snprintf(text, sizeof text, "< ok >");
        break;
    case 2:
        n = snprintf(text, sizeof text, "< error refused >");
        break;
    default: {
        uint16_t id = fz_u16(in);
        uint8_t len = fz_u8(in);
        bool ext = (len & 0x80u) != 0u;
        len = (uint8_t)(len % 9u);
        n = snprintf(text, sizeof text, ext ? "< frame %08X 12.000345 " : "< frame %03X 12.000345 ",
                     ext ? (unsigned)id : (unsigned)(id & 0x7FFu));
        for (uint8_t i = 0; i < len; ++i) {
            n += snprintf(text + n, sizeof text - (size_t)n, "%02X", (unsigned)fz_u8(in));
        }
        n += snprintf(text + n, sizeof text - (size_t)n, " >");
        break;
    }
    }
    fz_send(text, (size_t)n);
}

static void fz_socketcan_record(fz_in_t *in, uint8_t op)
{
    struct can_frame fr;
    memset(&fr, 0, sizeof fr);
    uint8_t sz = fz_u8(in);
    fr.can_id = fz_u32(in);
    fr.can_dlc = fz_u8(in);
    (void)fz_bytes(in, fr.data, sizeof fr.data);
    size_t n = sizeof fr;
    if ((op & 4u) != 0u) { /* a well-formed standard frame */
        fr.can_id &= CAN_SFF_MASK;
        fr.can_dlc = (uint8_t)(fr.can_dlc % 9u);
    } else if (sz >= 0xF0u) {
        n = sz & 0x0Fu; /* a short record */
    }
    fz_send(&fr, n);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char errbuf[1 << 16];
    static bool buffered = false;
    if (!buffered) { /* the client's "bus lost" lines, written in blocks (ASan writes its own) */
        setvbuf(stderr, errbuf, _IOFBF, sizeof errbuf);
        buffered = true;
    }
    fz_in_t in = {data, size};
    uint8_t mode = fz_u8(&in);
    g.socketcan = (mode & 1u) != 0u;
    char spec[64];
    char err[128];
    if (g.socketcan) {
        snprintf(spec, sizeof spec, "socketcan:vcan0");
    } else {
        fz_listen();
        snprintf(spec, sizeof spec, "socketcand:127.0.0.1:%d:" FZ_BUS, g.port);
    }
    FZ_CHECK(can_io_parse(&g.io, spec, err, sizeof err) == 0, "%s", err);
    g.io.rx = fz_rx;
    g.io.rx_ctx = NULL;
    g.hal.ctx = NULL;
    g.hal.can_send = fz_can_send;
    g.hal.params_store = NULL;
    g.io_port.ctx = &g.sim;
    g.io_port.out = rc_sim_io_out;
    FZ_CHECK(rc_node_init(&g.node, (mode & 2u) != 0u ? 2u : 1u, false, &g.hal, &g.io_port) ==
                 RC_OK,
             "init");
    rc_sim_io_init(&g.sim, &g.node);
    g.peer = -1;
    g.now_ms = 1000;
    if (g.socketcan) {
        int sv[2];
        FZ_CHECK(socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv) == 0, "socketpair");
        (void)fcntl(sv[0], F_SETFL, fcntl(sv[0], F_GETFL) | O_NONBLOCK);
        /* what can_io_service does once its socket is bound */
        g.io.fd = sv[0];
        g.io.ready = true;
        g.io.reconnects = 1;
        fz_new_connection(sv[1]);
    }
    fz_service();
    int ops = 0;
    while (fz_more(&in) && ops++ < 256) {
        uint32_t malformed = g.io.malformed;
        uint32_t dropped = g.io.dropped_tx;
        uint32_t reconnects = g.io.reconnects;
        uint8_t op = fz_u8(&in);
        switch (op & 3u) {
        case 0:
            if (g.socketcan) {
                fz_socketcan_record(&in, op);
            } else {
                uint8_t chunk[256];
                size_t n = fz_bytes(&in, chunk, (size_t)(op >> 2) * 4u + 1u);
                fz_send(chunk, n);
            }
            fz_read();
            break;
        case 1:
            if (g.socketcan) {
                fz_socketcan_record(&in, (uint8_t)(op | 4u));
            } else {
                fz_element(&in, op);
            }
            fz_read();
            break;
        case 2:
            g.now_ms += 1u + (uint64_t)(op >> 2) * 7u;
            fz_service();
            break;
        default:
            if (!g.socketcan) { /* the hub goes away */
                fz_hang_up();
                fz_read();
            }
            break;
        }
        fz_check_dropped();
        fz_drain();
        FZ_CHECK(g.io.malformed >= malformed && g.io.dropped_tx >= dropped &&
                     g.io.reconnects >= reconnects,
                 "a counter of the bus client went down");
    }
    fz_drain();
    fz_hang_up();
    if (g.io.fd >= 0) {
        close(g.io.fd);
        g.io.fd = -1;
    }
    return 0;
}
