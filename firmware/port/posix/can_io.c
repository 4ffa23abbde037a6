/* CAN access for the POSIX port (see can_io.h). */
#include "can_io.h"

#include <errno.h>
#include <fcntl.h>
#include <net/if.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/raw.h>

#define RECONNECT_MS 200u
#define UNREACHABLE_WARN_MS 5000u /* how often a node says that its bus stays unreachable */

int can_io_parse(can_io_t *io, const char *spec, char *err, unsigned errlen)
{
    memset(io, 0, sizeof *io);
    io->fd = -1;
    sc_scanner_init(&io->scan);
    if (strncmp(spec, "socketcand:", 11) == 0) {
        const char *p = spec + 11;
        const char *c1 = strchr(p, ':');
        const char *c2 = c1 != NULL ? strchr(c1 + 1, ':') : NULL;
        if (c1 == NULL || c2 == NULL || c1 == p || c2[1] == '\0' || (size_t)(c1 - p) >= sizeof io->host ||
            strlen(c2 + 1) >= sizeof io->bus) {
            snprintf(err, errlen, "expected socketcand:HOST:PORT:BUS, got '%s'", spec);
            return -1;
        }
        memcpy(io->host, p, (size_t)(c1 - p));
        char *end = NULL;
        long port = strtol(c1 + 1, &end, 10);
        if (end != c2 || port <= 0 || port > 65535) {
            snprintf(err, errlen, "bad port in '%s'", spec);
            return -1;
        }
        io->port = (int)port;
        strcpy(io->bus, c2 + 1);
        io->kind = CAN_IO_SOCKETCAND;
        return 0;
    }
    if (strncmp(spec, "socketcan:", 10) == 0) {
        const char *ifname = spec + 10;
        if (*ifname == '\0' || strlen(ifname) >= IFNAMSIZ) {
            snprintf(err, errlen, "bad interface in '%s'", spec);
            return -1;
        }
        strcpy(io->bus, ifname);
        io->kind = CAN_IO_SOCKETCAN;
        return 0;
    }
    snprintf(err, errlen, "unknown bus '%s' (socketcand:HOST:PORT:BUS or socketcan:IFACE)", spec);
    return -1;
}

static void can_io_drop(can_io_t *io, uint64_t now_ms, const char *why)
{
    if (io->fd >= 0) {
        fprintf(stderr, "ringfw: bus %s lost (%s), reconnecting\n", io->bus, why);
        close(io->fd);
    }
    io->fd = -1;
    io->ready = false;
    io->stage = 0;
    io->dropped_tx += io->txframes;
    io->txlen = 0;
    io->txframes = 0;
    sc_scanner_init(&io->scan);
    io->retry_at_ms = now_ms + RECONNECT_MS;
}

static int can_io_connect_socketcand(can_io_t *io)
{
    struct addrinfo hints;
    struct addrinfo *res = NULL;
    char port[16];
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    snprintf(port, sizeof port, "%d", io->port);
    if (getaddrinfo(io->host, port, &hints, &res) != 0 || res == NULL) {
        errno = EHOSTUNREACH; /* reported as such: the host name does not resolve */
        return -1;
    }
    int fd = socket(res->ai_family, res->ai_socktype, res->ai_protocol);
    if (fd < 0) {
        freeaddrinfo(res);
        return -1;
    }
    if (connect(fd, res->ai_addr, res->ai_addrlen) != 0) {
        close(fd);
        freeaddrinfo(res);
        return -1;
    }
    freeaddrinfo(res);
    int one = 1;
    (void)setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    (void)fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    return fd;
}

static int can_io_connect_socketcan(can_io_t *io)
{
    int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd < 0) {
        return -1;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    strcpy(ifr.ifr_name, io->bus);
    if (ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
        close(fd);
        return -1;
    }
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) != 0) {
        close(fd);
        return -1;
    }
    (void)fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    return fd;
}

static int can_io_write_all(int fd, const char *buf, size_t len)
{
    size_t off = 0;
    int stalls = 0;
    while (off < len) {
        ssize_t n = send(fd, buf + off, len - off, MSG_NOSIGNAL);
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            if (errno == EAGAIN || errno == EWOULDBLOCK) {
                /* wait a little for room; a peer that stays full for 200 ms is stalled */
                struct pollfd pfd = {.fd = fd, .events = POLLOUT, .revents = 0};
                if (++stalls > 4 || poll(&pfd, 1, 50) < 0) {
                    return -1;
                }
                continue;
            }
            return -1;
        }
        off += (size_t)n;
    }
    return 0;
}

int can_io_service(can_io_t *io, uint64_t now_ms)
{
    if (io->fd >= 0 || now_ms < io->retry_at_ms) {
        return io->fd;
    }
    io->fd = io->kind == CAN_IO_SOCKETCAND ? can_io_connect_socketcand(io)
                                           : can_io_connect_socketcan(io);
    if (io->fd < 0) {
        if (now_ms >= io->warn_at_ms) {
            if (io->kind == CAN_IO_SOCKETCAND) {
                fprintf(stderr, "ringfw: bus unreachable: socketcand %s:%d (%s), still trying\n",
                        io->host, io->port, strerror(errno));
            } else {
                fprintf(stderr, "ringfw: bus unreachable: SocketCAN interface %s (%s), still trying\n",
                        io->bus, strerror(errno));
            }
            io->warn_at_ms = now_ms + UNREACHABLE_WARN_MS;
        }
        io->retry_at_ms = now_ms + RECONNECT_MS;
        return -1;
    }
    io->warn_at_ms = 0;
    io->reconnects++;
    io->ready = io->kind == CAN_IO_SOCKETCAN;
    io->stage = 0;
    if (io->ready) {
        fprintf(stderr, "ringfw: bus %s up\n", io->bus);
    }
    return io->fd;
}

static void can_io_socketcand_element(can_io_t *io, sc_kind_t kind, const sc_frame_t *f,
                                      uint64_t now_ms)
{
    char buf[96];
    if (kind == SC_MALFORMED || kind == SC_UNKNOWN) {
        io->malformed++;
        return;
    }
    if (!io->ready) {
        if (io->stage == 0 && kind == SC_HI) {
            int n = snprintf(buf, sizeof buf, "< open %s >", io->bus);
            if (n < 0 || can_io_write_all(io->fd, buf, (size_t)n) != 0) {
                can_io_drop(io, now_ms, "write failed");
                return;
            }
            io->stage = 1;
        } else if (io->stage == 1 && kind == SC_OK) {
            if (can_io_write_all(io->fd, "< rawmode >", 11) != 0) {
                can_io_drop(io, now_ms, "write failed");
                return;
            }
            io->stage = 2;
        } else if (io->stage == 2 && kind == SC_OK) {
            io->ready = true;
            fprintf(stderr, "ringfw: bus %s up (socketcand %s:%d)\n", io->bus, io->host, io->port);
        } else if (kind == SC_ERROR) {
            can_io_drop(io, now_ms, "server refused the handshake");
        } else {
            io->malformed++;
        }
        return;
    }
    if (kind == SC_FRAME) {
        if (!f->extended && io->rx != NULL) {
            io->rx(io->rx_ctx, f->id, f->data, f->len);
        }
    } else if (kind == SC_ERROR) {
        io->malformed++;
    }
}

void can_io_read(can_io_t *io, uint64_t now_ms)
{
    if (io->fd < 0) {
        return;
    }
    if (io->kind == CAN_IO_SOCKETCAN) {
        for (int k = 0; k < 64; ++k) {
            struct can_frame fr;
            ssize_t n = read(io->fd, &fr, sizeof fr);
            if (n < 0) {
                if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
                    can_io_drop(io, now_ms, strerror(errno));
                }
                return;
            }
            if (n != (ssize_t)sizeof fr || fr.can_dlc > 8u) {
                io->malformed++;
                continue;
            }
            if ((fr.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) == 0u && io->rx != NULL) {
                io->rx(io->rx_ctx, fr.can_id & CAN_SFF_MASK, fr.data, fr.can_dlc);
            }
        }
        return;
    }
    uint8_t buf[4096];
    for (int k = 0; k < 16; ++k) {
        ssize_t n = recv(io->fd, buf, sizeof buf, 0);
        if (n == 0) {
            can_io_drop(io, now_ms, "hub closed the connection");
            return;
        }
        if (n < 0) {
            if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
                can_io_drop(io, now_ms, strerror(errno));
            }
            return;
        }
        for (ssize_t i = 0; i < n && io->fd >= 0; ++i) {
            sc_frame_t f;
            sc_kind_t kind = sc_scanner_byte(&io->scan, buf[i], &f);
            if (kind != SC_NONE) {
                can_io_socketcand_element(io, kind, &f, now_ms);
            }
        }
        if (io->fd < 0) {
            return;
        }
    }
}

bool can_io_up(const can_io_t *io)
{
    return io->fd >= 0 && io->ready;
}

int can_io_send(can_io_t *io, uint32_t id, const uint8_t *data, uint8_t len)
{
    if (!can_io_up(io) || len > 8u || id > 0x7FFu) {
        io->dropped_tx++;
        return -1;
    }
    if (io->kind == CAN_IO_SOCKETCAN) {
        struct can_frame fr;
        memset(&fr, 0, sizeof fr);
        fr.can_id = id;
        fr.can_dlc = len;
        memcpy(fr.data, data, len);
        if (write(io->fd, &fr, sizeof fr) != (ssize_t)sizeof fr) {
            io->dropped_tx++;
            return -1;
        }
        return 0;
    }
    sc_frame_t f;
    f.id = id;
    f.extended = false;
    f.len = len;
    memcpy(f.data, data, len);
    char buf[96];
    int n = sc_format_send(&f, buf, sizeof buf);
    if (n < 0) {
        io->dropped_tx++;
        return -1;
    }
    if (io->txlen + (size_t)n > sizeof io->txbuf && can_io_flush(io) != 0) {
        io->dropped_tx++;
        return -1;
    }
    memcpy(io->txbuf + io->txlen, buf, (size_t)n);
    io->txlen += (size_t)n;
    io->txframes++;
    return 0;
}

int can_io_flush(can_io_t *io)
{
    if (io->txlen == 0) {
        return 0;
    }
    if (io->fd < 0 || can_io_write_all(io->fd, io->txbuf, io->txlen) != 0) {
        can_io_drop(io, 0, "write failed"); /* counts the frames held as dropped */
        return -1;
    }
    io->txlen = 0;
    io->txframes = 0;
    return 0;
}
