/* ringclimb firmware as a Linux process (the POSIX port).  One process stands in for one ring
 * controller: it owns the node core, connects it to a CAN bus (socketcand client or SocketCAN),
 * serves the console on a pseudo-terminal or on stdin/stdout, and keeps the parameters in a
 * non-volatile store (rc_nv.h over nv_file.h: two banks in one file, power-cut safe).  The
 * ring's sensors, legs and clamp (the core's rc_io.h) are the HIL simulation's I/O frames on the
 * same bus (firmware/port/sim/rc_sim_io.h), with either clock: this process has no other wiring.
 *
 *   ringfw [--node 1|2] [--can socketcand:HOST:PORT:BUS | socketcan:IFACE]
 *          --console pty|stdio [--params FILE] [--params-import TEXT] [--clock sim|wall]
 *   ringfw [--node 1|2] [--params FILE] [--params-import TEXT] --params-export TEXT
 */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "can_io.h"
#include "nv_file.h"
#include "params_file.h"
#include "rc_console.h"
#include "rc_node.h"
#include "rc_sim_io.h"
#include "rc_proto_enums.h"
#include "ringclimb.h"

/* Console output waiting for the pty's reader.  Replies are queued whole and written as the
 * reader takes them; input is fed to the console only while a whole reply of the largest size
 * fits, so under any burst every line gets its one reply, whole, and a reader that stops
 * reading stops the console's input (the sender's writes wait), never the node. */
#define CONSOLE_OUT_CAP 16384u
#define CONSOLE_IN_CHUNK 512u

typedef struct {
    int console_in;
    int console_out;
    bool console_is_pty;
    int console_slave; /* our own handle on the pty's slave side (kept open) */
    char out[CONSOLE_OUT_CAP]; /* pty: replies not yet taken by the reader */
    size_t out_len;
    uint32_t out_lost; /* replies that found no room (never expected; reported on stderr) */
    uint8_t in[CONSOLE_IN_CHUNK]; /* input read but not yet fed to the console */
    size_t in_len;
    size_t in_pos;
    const char *params_path;
    nv_file_t nv_file;
    rc_nv_t nv;
    bool nv_usable;    /* the store was read (rc_nv_boot ran) */
    /* events this port reports in a FaultReport once the bus is up */
    uint8_t boot_event;      /* RC_FC_PARAM_FALLBACK / RC_FC_PARAM_STORE, 0 = none */
    int32_t boot_detail;
    /* another sender of this node's frames (a second node with the same number) */
    uint32_t dup_frames;
    uint32_t dup_id;
    uint64_t dup_last_ms;
    uint64_t dup_report_ms;
    bool dup_active;
    can_io_t can;
    bool have_can;
    rc_node_t node;
    rc_sim_io_t sim;
    rc_console_t con;
    rc_hal_t hal;
    rc_io_port_t io;
} app_t;

static volatile sig_atomic_t g_stop = 0;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static uint64_t now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u;
}

/* Write what the pty's reader takes now (non-blocking); 0, or -1 when the pty is broken. */
static int console_flush(app_t *app)
{
    size_t off = 0;
    while (off < app->out_len) {
        ssize_t n = write(app->console_out, app->out + off, app->out_len - off);
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            if (errno == EAGAIN || errno == EWOULDBLOCK) {
                break;
            }
            app->out_len = 0;
            return -1;
        }
        off += (size_t)n;
    }
    memmove(app->out, app->out + off, app->out_len - off);
    app->out_len -= off;
    return 0;
}

static void console_write(void *ctx, const char *data, size_t len)
{
    app_t *app = ctx;
    if (app->console_is_pty) {
        if (len > sizeof app->out - app->out_len) {
            (void)console_flush(app);
        }
        if (len > sizeof app->out - app->out_len) {
            /* cannot happen: input is fed only while a reply of the largest size fits */
            if (app->out_lost++ == 0u) {
                fprintf(stderr, "ringfw: console reply of %zu bytes found no room\n", len);
            }
            return;
        }
        memcpy(app->out + app->out_len, data, len);
        app->out_len += len;
        return;
    }
    size_t off = 0;
    while (off < len) {
        ssize_t n = write(app->console_out, data + off, len - off);
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            exit(1); /* stdout gone */
        }
        off += (size_t)n;
    }
}

/* Room for one more reply of the largest size (a reply is at most one rc_text_t, its CRC and
 * line end included). */
static bool console_room(const app_t *app)
{
    return !app->console_is_pty || sizeof app->out - app->out_len >= RC_TEXT_CAP;
}

/* Feed buffered input byte by byte while a whole reply still fits (each byte ends at most one
 * line, so it produces at most one reply). */
static void console_feed_pending(app_t *app)
{
    while (app->in_pos < app->in_len && console_room(app)) {
        rc_console_feed(&app->con, &app->in[app->in_pos], 1u);
        app->in_pos++;
    }
    if (app->in_pos == app->in_len) {
        app->in_pos = 0;
        app->in_len = 0;
    }
}

static int hal_can_send(void *ctx, uint32_t id, const uint8_t *data, uint8_t len)
{
    app_t *app = ctx;
    return app->have_can ? can_io_send(&app->can, id, data, len) : -1;
}

static int hal_params_store(void *ctx, const rc_params_t *params)
{
    app_t *app = ctx;
    if (app->params_path == NULL) {
        return 0; /* no storage configured: the value lives until the process ends */
    }
    if (!app->nv_usable) {
        fprintf(stderr, "ringfw: %s: parameters not stored (the store cannot be used)\n",
                app->params_path);
        return -1;
    }
    int rc = rc_nv_write(&app->nv, params);
    if (rc != RC_OK) {
        fprintf(stderr, "ringfw: %s: parameters not stored (error %d), the stored set is unchanged\n",
                app->params_path, rc);
        return -1;
    }
    return 0;
}

static int load_import(app_t *app, const char *import_path);

static const char *bank_name(uint8_t st)
{
    static const char *const names[] = {"valid", "blank", "bad", "unreadable"};
    return st < 4u ? names[st] : "?";
}

/* Boot the parameters from the store (--params) and the text file (--params-import).  The
 * node boots whatever the store's state: on the best valid bank, or on defaults with a fault;
 * every fallback is named on stderr and, once the bus is up, in a FaultReport. */
static int load_params(app_t *app, const char *import_path)
{
    char err[512];
    if (app->params_path != NULL) {
        int open_rc = nv_file_open(&app->nv_file, app->params_path, err, sizeof err);
        if (open_rc == NV_FILE_UNUSABLE) {
            /* nothing to read: defaults, and the fault says the set is lost */
            rc_node_nv_boot(&app->node, RC_NODE_NV_LOST, 0x0303u);
            fprintf(stderr, "ringfw: --params: %s: running on defaults, fault PARAM_LOST raised\n",
                    err);
            return load_import(app, import_path);
        }
        app->nv_usable = true;
        if (open_rc == NV_FILE_DEGRADED) {
            fprintf(stderr, "ringfw: --params: %s\n", err);
        }
        rc_params_t p;
        int rc = rc_nv_boot(&app->nv, &app->nv_file.io, &p);
        uint16_t detail = (uint16_t)(app->nv.bank[0] | (app->nv.bank[1] << 8));
        if (open_rc == NV_FILE_DEGRADED) {
            app->boot_event = (uint8_t)RC_FC_PARAM_STORE;
            app->boot_detail = detail;
        }
        if (rc == RC_OK && rc_node_load_params(&app->node, &p) == RC_OK) {
            rc_node_nv_boot(&app->node, RC_NODE_NV_STORED, detail);
            int other = 1 - app->nv.active;
            uint8_t st = app->nv.bank[other];
            if (st == (uint8_t)RC_NV_BANK_BAD || st == (uint8_t)RC_NV_BANK_IO) {
                fprintf(stderr,
                        "ringfw: %s: bank %d %s: running on bank %d's set (seq %lu), event "
                        "PARAM_FALLBACK\n",
                        app->params_path, other, bank_name(st), app->nv.active,
                        (unsigned long)app->nv.seq);
                app->boot_event = (uint8_t)RC_FC_PARAM_FALLBACK;
                app->boot_detail = (int32_t)detail | (int32_t)app->nv.active << 16;
            }
        } else if (rc == RC_NV_BLANK) {
            rc_node_nv_boot(&app->node, RC_NODE_NV_BLANK, detail);
        } else {
            rc_node_nv_boot(&app->node, RC_NODE_NV_LOST, detail);
            fprintf(stderr,
                    "ringfw: %s: no valid parameter set (bank 0 %s, bank 1 %s%s): running on "
                    "defaults, fault PARAM_LOST raised\n",
                    app->params_path, bank_name(app->nv.bank[0]), bank_name(app->nv.bank[1]),
                    rc == RC_OK ? ", the stored set does not fit the robot" : "");
        }
    }
    return load_import(app, import_path);
}

static int load_import(app_t *app, const char *import_path)
{
    char err[512];
    if (import_path != NULL) {
        rc_params_t p = app->node.params;
        if (access(import_path, R_OK) != 0) {
            fprintf(stderr, "ringfw: --params-import: %s: %s\n", import_path, strerror(errno));
            return -1;
        }
        if (params_file_load(import_path, &p, err, sizeof err) != 0) {
            fprintf(stderr, "ringfw: --params-import: %s\n", err);
            return -1;
        }
        if (rc_node_load_params(&app->node, &p) != RC_OK) {
            fprintf(stderr, "ringfw: --params-import: %s: the limits do not fit the robot\n",
                    import_path);
            return -1;
        }
        if (app->params_path != NULL && hal_params_store(app, &p) != 0) {
            return -1;
        }
    }
    return 0;
}

/* A frame of this node's own heartbeat: another sender has this node's number (a bus never
 * returns a node its own frames: the hub relays to the others, SocketCAN loops back only to
 * other sockets). */
static void note_duplicate(app_t *app, uint32_t id)
{
    uint64_t t = now_ms();
    app->dup_frames++;
    app->dup_id = id;
    app->dup_last_ms = t;
    if (!app->dup_active) {
        app->dup_active = true;
        app->dup_report_ms = 0;
        fprintf(stderr,
                "ringfw: node %u: another node %u is on the bus (its Heartbeat_N%u, id 0x%03X, "
                "came from another sender): fault DUPLICATE_NODE reported\n",
                (unsigned)app->node.id, (unsigned)app->node.id, (unsigned)app->node.id,
                (unsigned)id);
    }
}

static void can_rx(void *ctx, uint32_t id, const uint8_t *data, uint8_t len)
{
    app_t *app = ctx;
    if (id == RINGCLIMB_HEARTBEAT_N1_FRAME_ID + app->node.id - 1u) {
        note_duplicate(app, id);
    }
    rc_sim_io_rx(&app->sim, id, data, len);
}

static void send_fault_event(app_t *app, uint8_t code, bool active, uint32_t count,
                             int32_t detail)
{
    struct ringclimb_fault_report_n1_t m = {0};
    uint8_t buf[8];
    m.node = app->node.id;
    m.active = active ? 1u : 0u;
    m.code = code;
    m.count = (uint8_t)(count > 255u ? 255u : count);
    m.detail = detail;
    int n = ringclimb_fault_report_n1_pack(buf, &m, sizeof buf);
    if (n > 0) {
        (void)can_io_send(&app->can, RINGCLIMB_FAULT_REPORT_N1_FRAME_ID + app->node.id - 1u, buf,
                          (uint8_t)n);
    }
}

/* The port's own reports: the store's boot event once the bus is up, the duplicate-node fault
 * every second while seen, cleared 2 s after the last duplicate frame. */
static void port_events(app_t *app, uint64_t t)
{
    if (!app->have_can || !can_io_up(&app->can)) {
        return;
    }
    if (app->boot_event != 0u) {
        send_fault_event(app, app->boot_event, false, 1u, app->boot_detail);
        app->boot_event = 0;
    }
    if (app->dup_active) {
        if (t - app->dup_last_ms > 2000u) {
            app->dup_active = false;
            send_fault_event(app, (uint8_t)RC_FC_DUPLICATE_NODE, false, app->dup_frames,
                             (int32_t)app->dup_id);
            fprintf(stderr, "ringfw: node %u: no other node %u heard for 2 s\n",
                    (unsigned)app->node.id, (unsigned)app->node.id);
        } else if (app->dup_report_ms == 0u || t - app->dup_report_ms >= 1000u) {
            app->dup_report_ms = t;
            send_fault_event(app, (uint8_t)RC_FC_DUPLICATE_NODE, true, app->dup_frames,
                             (int32_t)app->dup_id);
        }
    }
}

static int open_pty(app_t *app)
{
    int fd = posix_openpt(O_RDWR | O_NOCTTY);
    if (fd < 0 || grantpt(fd) != 0 || unlockpt(fd) != 0) {
        perror("ringfw: pty");
        return -1;
    }
    const char *name = ptsname(fd);
    if (name == NULL) {
        perror("ringfw: ptsname");
        return -1;
    }
    /* raw mode from the start, on the slave side, so no line discipline touches the bytes.  The
     * slave stays open in this process: the master then never reports a hang-up while no client
     * has the port open, and clients may come and go. */
    int slave = open(name, O_RDWR | O_NOCTTY);
    if (slave < 0) {
        perror("ringfw: pty slave");
        return -1;
    }
    struct termios tio;
    if (tcgetattr(slave, &tio) == 0) {
        cfmakeraw(&tio);
        (void)tcsetattr(slave, TCSANOW, &tio);
    }
    app->console_slave = slave;
    (void)fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    printf("console: %s\n", name);
    fflush(stdout);
    app->console_in = fd;
    app->console_out = fd;
    app->console_is_pty = true;
    return 0;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: ringfw [--node 1|2] [--can SPEC] --console pty|stdio [--params FILE]\n"
            "              [--params-import TEXT] [--clock sim|wall]\n"
            "       ringfw [--node 1|2] [--params FILE] [--params-import TEXT] --params-export TEXT\n"
            "  --node N        ring controller: 1 = ring A (gait master), 2 = ring B (default 1)\n"
            "  --can SPEC      socketcand:HOST:PORT:BUS or socketcan:IFACE (default: no bus)\n"
            "  --console MODE  pty: create a pseudo-terminal and print its path;\n"
            "                  stdio: stdin/stdout, exit 0 at end of input\n"
            "  --params FILE   parameter store (two banks, created if missing), loaded at start,\n"
            "                  written on set; a power cut never leaves it without a valid set\n"
            "  --params-import TEXT  apply a name=value text file at start (and store it)\n"
            "  --params-export TEXT  write the parameters as a name=value text file and exit\n"
            "  --clock MODE    wall (default) or sim (time from the plant's SimTick frames)\n");
}

int main(int argc, char **argv)
{
    static app_t app;
    const char *console = NULL;
    const char *can_spec = NULL;
    const char *clock_mode = "wall";
    const char *import_path = NULL;
    const char *export_path = NULL;
    app.nv_file.fd = -1;
    long node_id = 1;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        bool has_value = i + 1 < argc;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        } else if (strcmp(a, "--console") == 0 && has_value) {
            console = argv[++i];
        } else if (strcmp(a, "--can") == 0 && has_value) {
            can_spec = argv[++i];
        } else if (strcmp(a, "--params") == 0 && has_value) {
            app.params_path = argv[++i];
        } else if (strcmp(a, "--params-import") == 0 && has_value) {
            import_path = argv[++i];
        } else if (strcmp(a, "--params-export") == 0 && has_value) {
            export_path = argv[++i];
        } else if (strcmp(a, "--clock") == 0 && has_value) {
            clock_mode = argv[++i];
        } else if (strcmp(a, "--node") == 0 && has_value) {
            char *end = NULL;
            node_id = strtol(argv[++i], &end, 10);
            if (*end != '\0' || (node_id != 1 && node_id != 2)) {
                fprintf(stderr, "ringfw: --node must be 1 or 2\n");
                return 2;
            }
        } else {
            fprintf(stderr, "ringfw: unknown or incomplete option '%s'\n", a);
            usage(stderr);
            return 2;
        }
    }
    if (export_path != NULL) {
        app.hal.ctx = &app;
        rc_node_init(&app.node, (uint8_t)node_id, false, &app.hal, NULL);
        if (load_params(&app, import_path) != 0) {
            return 2;
        }
        if (params_file_store(export_path, &app.node.params) != 0) {
            fprintf(stderr, "ringfw: --params-export: %s: %s\n", export_path, strerror(errno));
            return 1;
        }
        return 0;
    }
    if (console == NULL || (strcmp(console, "stdio") != 0 && strcmp(console, "pty") != 0)) {
        fprintf(stderr, "ringfw: --console pty|stdio is required\n");
        usage(stderr);
        return 2;
    }
    if (strcmp(clock_mode, "wall") != 0 && strcmp(clock_mode, "sim") != 0) {
        fprintf(stderr, "ringfw: --clock must be sim or wall\n");
        return 2;
    }
    bool sim = strcmp(clock_mode, "sim") == 0;
    if (sim && can_spec == NULL) {
        fprintf(stderr, "ringfw: --clock sim needs --can (the plant's ticks come over the bus)\n");
        return 2;
    }
    char err[512];
    if (can_spec != NULL) {
        if (can_io_parse(&app.can, can_spec, err, sizeof err) != 0) {
            fprintf(stderr, "ringfw: --can: %s\n", err);
            return 2;
        }
        app.can.rx = can_rx;
        app.can.rx_ctx = &app;
        app.have_can = true;
    }
    app.hal.ctx = &app;
    app.hal.can_send = hal_can_send;
    app.hal.params_store = hal_params_store;
    app.io.ctx = &app.sim;
    app.io.out = rc_sim_io_out;
    rc_node_init(&app.node, (uint8_t)node_id, sim, &app.hal, &app.io);
    rc_sim_io_init(&app.sim, &app.node);
    if (load_params(&app, import_path) != 0) {
        return 2;
    }
    if (strcmp(console, "pty") == 0) {
        if (open_pty(&app) != 0) {
            return 1;
        }
    } else {
        app.console_in = STDIN_FILENO;
        app.console_out = STDOUT_FILENO;
    }
    rc_console_init(&app.con, &app.node, console_write, &app, app.console_is_pty ? "\r\n" : "\n");
    app.con.echo = app.console_is_pty; /* a terminal: a person may be typing (miniterm) */
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    signal(SIGPIPE, SIG_IGN);
    uint64_t t0 = now_ms();
    bool console_open = true;
    while (!g_stop) {
        uint64_t t = now_ms();
        struct pollfd pfd[2];
        int nfd = 0;
        int console_slot = -1;
        int can_slot = -1;
        if (console_open) {
            if (app.console_is_pty && app.out_len > 0u && console_flush(&app) != 0) {
                console_open = false;
                fprintf(stderr, "ringfw: console closed (%s)\n", strerror(errno));
            }
            console_feed_pending(&app);
        }
        if (console_open) {
            short ev = 0;
            if (app.in_len == 0u && console_room(&app)) {
                ev |= POLLIN; /* more input only when its replies have room */
            }
            if (app.console_is_pty && app.out_len > 0u) {
                ev |= POLLOUT;
            }
            pfd[nfd].fd = app.console_in;
            pfd[nfd].events = ev;
            console_slot = nfd++;
        }
        if (app.have_can) {
            port_events(&app, t);
            (void)can_io_flush(&app.can); /* what the last pass sent, in one write */
            int fd = can_io_service(&app.can, t);
            if (fd >= 0) {
                pfd[nfd].fd = fd;
                pfd[nfd].events = POLLIN;
                can_slot = nfd++;
            }
        }
        int timeout = sim ? 50 : 5;
        int rc = poll(pfd, (nfds_t)nfd, timeout);
        if (rc < 0 && errno != EINTR) {
            perror("ringfw: poll");
            return 1;
        }
        t = now_ms();
        if (can_slot >= 0 && (pfd[can_slot].revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
            can_io_read(&app.can, t);
        }
        if (console_slot >= 0 && (pfd[console_slot].events & POLLIN) != 0 &&
            (pfd[console_slot].revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
            ssize_t n = read(app.console_in, app.in, sizeof app.in);
            if (n > 0) {
                app.in_len = (size_t)n;
                app.in_pos = 0;
                console_feed_pending(&app);
            } else if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
                if (!app.console_is_pty) {
                    break; /* end of input: done */
                }
                console_open = false; /* a broken pty: keep serving the bus */
                fprintf(stderr, "ringfw: console closed (%s)\n", n == 0 ? "eof" : strerror(errno));
            }
        }
        if (!sim) {
            rc_node_step(&app.node, (uint32_t)(t - t0));
        }
    }
    return 0;
}
