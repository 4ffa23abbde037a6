/* ringclimb firmware core — serial console (see rc_console.h). */
#include "rc_console.h"

#include "rc_crc16.h"
#include "rc_fit.h"
#include "rc_ik.h"
#include "rc_pose.h"

#define RC_CON_POS_MAX_UM 2000000LL          /* |x|, |y|, |z| typed to `ik` */
#define RC_CON_ANGLE_MAX_UDEG 3600000000LL   /* |angle| typed to `ik` (ten turns) */

typedef struct {
    const char *name;
    const char *usage;
    void (*run)(rc_console_t *con, int argc, char **argv, rc_text_t *reply);
} rc_command_t;

static void rc_cmd_help(rc_console_t *con, int argc, char **argv, rc_text_t *reply);
static void rc_cmd_ik(rc_console_t *con, int argc, char **argv, rc_text_t *reply);
static void rc_cmd_fit(rc_console_t *con, int argc, char **argv, rc_text_t *reply);
static void rc_cmd_version(rc_console_t *con, int argc, char **argv, rc_text_t *reply);
static void rc_cmd_status(rc_console_t *con, int argc, char **argv, rc_text_t *reply);
static void rc_cmd_params(rc_console_t *con, int argc, char **argv, rc_text_t *reply);
static void rc_cmd_get(rc_console_t *con, int argc, char **argv, rc_text_t *reply);
static void rc_cmd_set(rc_console_t *con, int argc, char **argv, rc_text_t *reply);
static void rc_cmd_motion(rc_console_t *con, int argc, char **argv, rc_text_t *reply);
static void rc_cmd_crc(rc_console_t *con, int argc, char **argv, rc_text_t *reply);

static const rc_command_t rc_commands[] = {
    {"help", "help [command]", rc_cmd_help},
    {"ik", "ik <x_mm> <y_mm> <z_mm> <roll_deg> <pitch_deg> <yaw_deg>", rc_cmd_ik},
    {"fit", "fit <d1_mm> <d2_mm> <d3_mm>", rc_cmd_fit},
    {"version", "version", rc_cmd_version},
    {"status", "status", rc_cmd_status},
    {"params", "params", rc_cmd_params},
    {"get", "get <name>", rc_cmd_get},
    {"set", "set <name> <value>", rc_cmd_set},
    {"climb", "climb <mm>", rc_cmd_motion},
    {"descend", "descend <mm>", rc_cmd_motion},
    {"stop", "stop", rc_cmd_motion},
    {"home", "home", rc_cmd_motion},
    {"estop", "estop", rc_cmd_motion},
    {"resume", "resume", rc_cmd_motion},
    {"crc", "crc on|off", rc_cmd_crc},
};

#define RC_N_COMMANDS (sizeof rc_commands / sizeof rc_commands[0])

static const rc_command_t *rc_find(const char *name)
{
    for (size_t k = 0; k < RC_N_COMMANDS; ++k) {
        if (rc_str_eq(name, rc_commands[k].name)) {
            return &rc_commands[k];
        }
    }
    return NULL;
}

static void rc_usage(const rc_command_t *cmd, rc_text_t *reply)
{
    rc_text_str(reply, "err usage: ");
    rc_text_str(reply, cmd->usage);
}

static void rc_cmd_help(rc_console_t *con, int argc, char **argv, rc_text_t *reply)
{
    (void)con;
    if (argc == 2) {
        const rc_command_t *cmd = rc_find(argv[1]);
        if (cmd == NULL) {
            rc_text_str(reply, "err unknown command '");
            rc_text_str(reply, argv[1]);
            rc_text_str(reply, "'");
            return;
        }
        rc_text_str(reply, "ok usage: ");
        rc_text_str(reply, cmd->usage);
        return;
    }
    if (argc != 1) {
        rc_usage(rc_find("help"), reply);
        return;
    }
    rc_text_str(reply, "ok commands:");
    for (size_t i = 0; i < RC_N_COMMANDS; ++i) {
        rc_text_str(reply, " ");
        rc_text_str(reply, rc_commands[i].name);
    }
    rc_text_str(reply, " (help <command> for its usage)");
}

static void rc_bad_number(rc_text_t *reply, int index, const char *tok)
{
    rc_text_str(reply, "err bad_number arg=");
    rc_text_int(reply, index);
    rc_text_str(reply, " value='");
    rc_text_str(reply, tok);
    rc_text_str(reply, "'");
}

static void rc_out_of_range(rc_text_t *reply, int index, const char *what)
{
    rc_text_str(reply, "err out_of_range arg=");
    rc_text_int(reply, index);
    rc_text_str(reply, " ");
    rc_text_str(reply, what);
}

static void rc_cmd_ik(rc_console_t *con, int argc, char **argv, rc_text_t *reply)
{
    if (argc != 7) {
        rc_usage(rc_find("ik"), reply);
        return;
    }
    int64_t v[6];
    for (int i = 0; i < 6; ++i) {
        if (rc_parse_fixed(argv[i + 1], i < 3 ? 3u : 6u, &v[i]) != RC_OK) {
            rc_bad_number(reply, i + 1, argv[i + 1]);
            return;
        }
        if (i < 3 && (v[i] > RC_CON_POS_MAX_UM || v[i] < -RC_CON_POS_MAX_UM)) {
            rc_out_of_range(reply, i + 1, "limit_mm=2000");
            return;
        }
        if (i >= 3 && (v[i] > RC_CON_ANGLE_MAX_UDEG || v[i] < -RC_CON_ANGLE_MAX_UDEG)) {
            rc_out_of_range(reply, i + 1, "limit_deg=3600");
            return;
        }
    }
    int32_t p_um[3] = {(int32_t)v[0], (int32_t)v[1], (int32_t)v[2]};
    rc_pose_t pose;
    rc_pose_from_euler(p_um, v[3], v[4], v[5], &pose);
    rc_ik_out_t ik;
    int rc = rc_ik(&con->node->robot, &pose, &ik);
    switch (rc) {
    case RC_OK:
        rc_text_str(reply, "ok legs_um=");
        for (int i = 0; i < RC_LEGS; ++i) {
            if (i > 0) {
                rc_text_str(reply, ",");
            }
            rc_text_int(reply, ik.len_um[i]);
        }
        return;
    case RC_ERR_LEG_SHORT:
    case RC_ERR_LEG_LONG:
        rc_text_str(reply, rc == RC_ERR_LEG_SHORT ? "err leg_too_short leg=" : "err leg_too_long leg=");
        rc_text_int(reply, ik.leg + 1);
        rc_text_str(reply, " len_um=");
        rc_text_int(reply, ik.len_um[ik.leg]);
        rc_text_str(reply, rc == RC_ERR_LEG_SHORT ? " min_um=" : " max_um=");
        rc_text_int(reply, rc == RC_ERR_LEG_SHORT ? con->node->robot.leg_min_um : con->node->robot.leg_max_um);
        return;
    case RC_ERR_JOINT_A:
    case RC_ERR_JOINT_B:
        rc_text_str(reply, rc == RC_ERR_JOINT_A ? "err joint_angle_a leg=" : "err joint_angle_b leg=");
        rc_text_int(reply, ik.leg + 1);
        rc_text_str(reply, " max_deg=");
        rc_text_fixed(reply, con->node->robot.joint_angle_max_mdeg, 3u);
        return;
    case RC_ERR_SINGULAR:
        rc_text_str(reply, "err singular cond_max=");
        rc_text_int(reply, con->node->robot.cond_max);
        return;
    default:
        rc_text_str(reply, "err out_of_range pose");
        return;
    }
}

static void rc_cmd_fit(rc_console_t *con, int argc, char **argv, rc_text_t *reply)
{
    if (argc != 4) {
        rc_usage(rc_find("fit"), reply);
        return;
    }
    int32_t d_um[RC_SENSORS];
    for (int i = 0; i < RC_SENSORS; ++i) {
        int64_t v;
        if (rc_parse_fixed(argv[i + 1], 3u, &v) != RC_OK) {
            rc_bad_number(reply, i + 1, argv[i + 1]);
            return;
        }
        if (v < con->node->robot.sensor_min_um || v > con->node->robot.sensor_max_um) {
            rc_text_str(reply, "err reading_out_of_range sensor=");
            rc_text_int(reply, i + 1);
            rc_text_str(reply, " min_mm=");
            rc_text_fixed(reply, con->node->robot.sensor_min_um, 3u);
            rc_text_str(reply, " max_mm=");
            rc_text_fixed(reply, con->node->robot.sensor_max_um, 3u);
            return;
        }
        d_um[i] = (int32_t)v;
    }
    rc_fit_out_t fit;
    int rc = rc_fit_circle3(&con->node->robot, d_um, &fit);
    if (rc == RC_OK) {
        rc_text_str(reply, "ok dx_um=");
        rc_text_int(reply, fit.dx_um);
        rc_text_str(reply, " dy_um=");
        rc_text_int(reply, fit.dy_um);
        rc_text_str(reply, " r_um=");
        rc_text_int(reply, fit.r_um);
    } else if (rc == RC_ERR_DEGENERATE) {
        rc_text_str(reply, "err degenerate points are (nearly) collinear max_radius_mm=");
        rc_text_fixed(reply, con->node->robot.fit_max_radius_um, 3u);
    } else {
        rc_text_str(reply, "err reading_out_of_range");
    }
}

static void rc_cmd_version(rc_console_t *con, int argc, char **argv, rc_text_t *reply)
{
    if (argc != 1) {
        rc_usage(rc_find(argv[0]), reply);
        return;
    }
    rc_text_str(reply, "ok ringclimb-fw " RC_FW_VERSION " node=");
    rc_text_int(reply, con->node->id);
}

static void rc_cmd_status(rc_console_t *con, int argc, char **argv, rc_text_t *reply)
{
    if (argc != 1) {
        rc_usage(rc_find(argv[0]), reply);
        return;
    }
    const rc_node_t *n = con->node;
    rc_text_str(reply, "ok node=");
    rc_text_int(reply, n->id);
    rc_text_str(reply, n->id == 1u ? " role=gait_master state=" : " role=follower state=");
    rc_text_str(reply, rc_node_state_name(n->state));
    rc_text_str(reply, " faults=0x");
    rc_text_hex(reply, n->faults, 8u);
    rc_text_str(reply, " clamp=");
    rc_text_str(reply, rc_node_clamp_name(n->ring.clamp));
    rc_text_str(reply, " clock=");
    rc_text_str(reply, n->sim_clock ? "sim" : "wall");
    rc_text_str(reply, " rx=");
    rc_text_int(reply, n->bus.rx_frames);
    rc_text_str(reply, " rejected=");
    rc_text_int(reply, n->bus.rx_rejected);
    rc_text_str(reply, " last_reject=");
    rc_text_str(reply, rc_node_reject_name(n->bus.last_reject));
    rc_text_str(reply, " tx=");
    rc_text_int(reply, n->bus.tx_frames);
    rc_text_str(reply, " console_rejected=");
    rc_text_int(reply, con->lines_rejected);
    static const char *const nv[] = {"none", "stored", "blank", "lost"};
    rc_text_str(reply, " params=");
    rc_text_str(reply, nv[n->nv_state & 3u]);
    if ((n->faults & RC_FAULT_PARAM) != 0u) {
        rc_text_str(reply, " fault=param_lost banks=0x");
        rc_text_hex(reply, n->nv_detail, 4u);
    }
    if (n->id == 1u) {
        rc_text_str(reply, " gait=");
        rc_text_str(reply, rc_gait_state_name(n->ring.gait.state));
        rc_text_str(reply, " gait_fault=");
        rc_text_str(reply, rc_gait_fault_name(n->ring.gait.fault));
        rc_text_str(reply, " intervals=");
        rc_text_int(reply, n->ring.gait.intervals);
    }
}

static void rc_cmd_params(rc_console_t *con, int argc, char **argv, rc_text_t *reply)
{
    if (argc != 1) {
        rc_usage(rc_find(argv[0]), reply);
        return;
    }
    rc_text_str(reply, "ok");
    for (int i = 0; i < (int)RC_PARAM_COUNT; ++i) {
        const rc_param_def_t *d = rc_param_def(i);
        rc_text_str(reply, i == 0 ? " " : ",");
        rc_text_str(reply, d->name);
        rc_text_str(reply, "=");
        rc_text_int(reply, con->node->params.v[i]);
    }
}

static void rc_param_line(rc_text_t *reply, const rc_param_def_t *d, int32_t v)
{
    rc_text_str(reply, "ok ");
    rc_text_str(reply, d->name);
    rc_text_str(reply, "=");
    rc_text_int(reply, v);
    rc_text_str(reply, " id=");
    rc_text_int(reply, rc_param_id((int)(d - rc_param_def(0))));
    rc_text_str(reply, " min=");
    rc_text_int(reply, d->min);
    rc_text_str(reply, " max=");
    rc_text_int(reply, d->max);
}

static void rc_cmd_get(rc_console_t *con, int argc, char **argv, rc_text_t *reply)
{
    if (argc != 2) {
        rc_usage(rc_find(argv[0]), reply);
        return;
    }
    int index = rc_param_find_name(argv[1]);
    int32_t v = 0;
    if (index < 0 || rc_node_param_get(con->node, index, &v) != RC_PST_OK) {
        rc_text_str(reply, "err unknown_parameter '");
        rc_text_str(reply, argv[1]);
        rc_text_str(reply, "' (try params)");
        return;
    }
    rc_param_line(reply, rc_param_def(index), v);
}

static void rc_cmd_set(rc_console_t *con, int argc, char **argv, rc_text_t *reply)
{
    if (argc != 3) {
        rc_usage(rc_find(argv[0]), reply);
        return;
    }
    int index = rc_param_find_name(argv[1]);
    if (index < 0) {
        rc_text_str(reply, "err unknown_parameter '");
        rc_text_str(reply, argv[1]);
        rc_text_str(reply, "' (try params)");
        return;
    }
    const rc_param_def_t *d = rc_param_def(index);
    int64_t v;
    int rc = rc_parse_int(argv[2], INT32_MIN, INT32_MAX, &v);
    if (rc != RC_OK) {
        rc_text_str(reply, "err bad_number value='");
        rc_text_str(reply, argv[2]);
        rc_text_str(reply, "' (an integer in the unit of the name)");
        return;
    }
    rc_param_status_t st = rc_node_param_set(con->node, index, (int32_t)v);
    switch (st) {
    case RC_PST_OK:
        rc_param_line(reply, d, con->node->params.v[index]);
        return;
    case RC_PST_REFUSED_MOVING:
    case RC_PST_REFUSED_UNCLAMPED:
        rc_text_str(reply, st == RC_PST_REFUSED_MOVING ? "err refused_not_idle"
                                                      : "err refused_unclamped");
        rc_text_str(reply, ": set only while idle with both rings clamped");
        return;
    case RC_PST_STORE_FAILED:
        rc_text_str(reply, "err store_failed: parameter not changed");
        return;
    default:
        rc_text_str(reply, "err out_of_range ");
        rc_text_str(reply, d->name);
        rc_text_str(reply, " min=");
        rc_text_int(reply, d->min);
        rc_text_str(reply, " max=");
        rc_text_int(reply, d->max);
        rc_text_str(reply, " (and consistent with the other limits)");
        return;
    }
}

static void rc_cmd_motion(rc_console_t *con, int argc, char **argv, rc_text_t *reply)
{
    const rc_command_t *self = rc_find(argv[0]);
    rc_cmd_t cmd = rc_str_eq(argv[0], "climb")     ? RC_CMD_CLIMB
                   : rc_str_eq(argv[0], "descend") ? RC_CMD_DESCEND
                   : rc_str_eq(argv[0], "stop")    ? RC_CMD_STOP
                   : rc_str_eq(argv[0], "home")    ? RC_CMD_HOME
                   : rc_str_eq(argv[0], "estop")   ? RC_CMD_ESTOP
                                                   : RC_CMD_RESUME;
    bool wants_arg = cmd == RC_CMD_CLIMB || cmd == RC_CMD_DESCEND;
    if (argc != (wants_arg ? 2 : 1)) {
        rc_usage(self, reply);
        return;
    }
    int64_t mm = 0;
    if (wants_arg) {
        int rc = rc_parse_int(argv[1], 1, RC_CLIMB_MAX_MM, &mm);
        if (rc != RC_OK) {
            rc_text_str(reply, rc == RC_ERR_RANGE ? "err out_of_range mm min=1 max="
                                                  : "err bad_number mm max=");
            rc_text_int(reply, RC_CLIMB_MAX_MM);
            return;
        }
    }
    uint16_t detail;
    rc_result_t res = rc_node_command(con->node, cmd, (int32_t)mm, &detail);
    if (res == RC_RES_OK) {
        rc_text_str(reply, "ok ");
        rc_text_str(reply, argv[0]);
        rc_text_str(reply, " state=");
    } else {
        rc_text_str(reply, "err ");
        rc_text_str(reply, rc_node_result_name(res));
        rc_text_str(reply, " state=");
    }
    rc_text_str(reply, rc_node_state_name(con->node->state));
}

static void rc_cmd_crc(rc_console_t *con, int argc, char **argv, rc_text_t *reply)
{
    if (argc != 2 || (!rc_str_eq(argv[1], "on") && !rc_str_eq(argv[1], "off"))) {
        rc_usage(rc_find(argv[0]), reply);
        return;
    }
    /* takes effect after this reply: `crc on` is answered with a CRC (the new mode), `crc off`
     * too (the command itself was a machine-mode line) */
    con->machine_next = rc_str_eq(argv[1], "on");
    con->machine = con->machine || con->machine_next;
    rc_text_str(reply, con->machine_next ? "ok crc on" : "ok crc off");
}

void rc_console_init(rc_console_t *con, rc_node_t *node, rc_console_write_fn write,
                     void *write_ctx, const char *eol)
{
    con->machine = false;
    con->machine_next = false;
    con->len = 0;
    con->overflow = false;
    con->bad_char = false;
    con->after_cr = false;
    con->echo = false;
    con->esc = 0;
    con->eol = eol;
    con->node = node;
    con->write = write;
    con->write_ctx = write_ctx;
    con->lines_ok = 0;
    con->lines_rejected = 0;
    con->line[0] = '\0';
}

static void rc_console_emit(rc_console_t *con, rc_text_t *reply)
{
    if (reply->truncated) {
        rc_text_clear(reply);
        rc_text_str(reply, "err reply_too_long");
    }
    if (reply->len >= 4u && reply->data[0] == 'e' && reply->data[1] == 'r' && reply->data[2] == 'r') {
        con->lines_rejected++;
    } else {
        con->lines_ok++;
    }
    if (con->machine) {
        uint16_t crc = rc_crc16((const uint8_t *)reply->data, reply->len);
        rc_text_str(reply, "*");
        rc_text_hex(reply, crc, 4u);
    }
    rc_text_str(reply, con->eol);
    con->write(con->write_ctx, reply->data, reply->len);
}

static bool rc_is_space(char c)
{
    return c == ' ';
}

void rc_console_line(rc_console_t *con, const char *line)
{
    char buf[RC_CONSOLE_LINE_MAX + 1];
    size_t n = 0;
    while (line[n] != '\0' && n < RC_CONSOLE_LINE_MAX) {
        buf[n] = line[n];
        ++n;
    }
    buf[n] = '\0';
    char *argv[RC_CONSOLE_ARGS_MAX];
    int argc = 0;
    rc_text_t *reply = &con->reply;
    rc_text_clear(reply);
    if (con->machine && n > 0u) {
        /* the line must end in "*XXXX" over the text before the '*' */
        uint16_t want = 0;
        bool ok = n >= 5u && buf[n - 5u] == '*';
        for (size_t k = n - 4u; ok && k < n; ++k) {
            char c = buf[k];
            int h = c >= '0' && c <= '9' ? c - '0' : c >= 'A' && c <= 'F' ? c - 'A' + 10
                    : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
            ok = h >= 0;
            want = (uint16_t)((uint16_t)(want << 4) | (uint16_t)(h < 0 ? 0 : h));
        }
        if (!ok || rc_crc16((const uint8_t *)buf, n - 5u) != want) {
            rc_text_str(reply, "err crc (machine mode: end each command in *XXXX)");
            rc_console_emit(con, reply);
            return;
        }
        n -= 5u;
        buf[n] = '\0';
    }
    size_t i = 0;
    while (i < n) {
        while (i < n && rc_is_space(buf[i])) {
            buf[i++] = '\0';
        }
        if (i >= n) {
            break;
        }
        if (argc == RC_CONSOLE_ARGS_MAX) {
            rc_text_str(reply, "err too_many_arguments max=");
            rc_text_int(reply, RC_CONSOLE_ARGS_MAX);
            rc_console_emit(con, reply);
            return;
        }
        argv[argc++] = &buf[i];
        while (i < n && !rc_is_space(buf[i])) {
            ++i;
        }
    }
    if (argc == 0) {
        return; /* empty line: no reply */
    }
    const rc_command_t *cmd = rc_find(argv[0]);
    if (cmd != NULL) {
        con->machine_next = con->machine;
        cmd->run(con, argc, argv, reply);
        rc_console_emit(con, reply);
        con->machine = con->machine_next;
        return;
    }
    rc_text_str(reply, "err unknown command '");
    rc_text_str(reply, argv[0]);
    rc_text_str(reply, "' (try help)");
    rc_console_emit(con, reply);
}

static void rc_console_end_line(rc_console_t *con)
{
    rc_text_t *reply = &con->reply;
    rc_text_clear(reply);
    if (con->overflow) {
        rc_text_str(reply, "err line_too_long max=");
        rc_text_int(reply, RC_CONSOLE_LINE_MAX);
        rc_console_emit(con, reply);
    } else if (con->bad_char) {
        rc_text_str(reply, "err bad_character (printable ASCII only)");
        rc_console_emit(con, reply);
    } else {
        con->line[con->len] = '\0';
        rc_console_line(con, con->line);
    }
    con->len = 0;
    con->overflow = false;
    con->bad_char = false;
}

/* what the typist sees (human mode with echo on only) */
static void rc_console_echo(rc_console_t *con, const char *text, size_t n)
{
    if (RC_CONSOLE_EDIT && con->echo && !con->machine) {
        con->write(con->write_ctx, text, n);
    }
}

/* the bytes of a key's escape sequence (ESC [ params final, ESC O x): true when b is one of them
 * (and is dropped); an ESC followed by anything else is dropped alone; a control byte other than
 * ESC is never part of a sequence (it ends one and counts as itself) */
static bool rc_console_in_escape(rc_console_t *con, uint8_t b)
{
    if (b == 0x1Bu) { /* ESC starts a sequence, also inside another */
        con->esc = 1u;
        return true;
    }
    switch (con->esc) {
    case 1u: /* after ESC */
        con->esc = b == '[' ? 2u : b == 'O' ? 3u : 0u;
        return con->esc != 0u;
    case 2u: /* CSI: parameter and intermediate bytes up to a final byte 0x40..0x7E */
        if (b < 0x20u || b > 0x7Eu) {
            con->esc = 0;
            return false;
        }
        if (b >= 0x40u) {
            con->esc = 0;
        }
        return true;
    case 3u: /* SS3: one more (printable) byte */
        con->esc = 0;
        return b >= 0x20u && b <= 0x7Eu;
    default:
        return false;
    }
}

void rc_console_feed(rc_console_t *con, const uint8_t *data, size_t len)
{
    for (size_t i = 0; i < len; ++i) {
        uint8_t b = data[i];
        bool was_cr = con->after_cr;
        con->after_cr = false;
        if (RC_CONSOLE_EDIT && rc_console_in_escape(con, b)) {
            continue;
        }
        if (b == '\r' || b == '\n') {
            if (b == '\n' && was_cr) {
                continue; /* second half of CRLF */
            }
            con->after_cr = b == '\r';
            rc_console_echo(con, con->eol, con->eol[1] != '\0' ? 2u : 1u);
            rc_console_end_line(con);
        } else if (b == 0x08u || b == 0x7Fu) {
            if (con->len > 0u && !con->overflow) {
                con->len--;
                rc_console_echo(con, "\b \b", 3u);
            }
        } else if (RC_CONSOLE_EDIT && b == 0x03u) { /* Ctrl-C: drop the line */
            con->len = 0;
            con->overflow = false;
            con->bad_char = false;
            rc_console_echo(con, "^C", 2u);
            rc_console_echo(con, con->eol, con->eol[1] != '\0' ? 2u : 1u);
        } else if (b == '\t' || (b >= 0x20u && b <= 0x7Eu)) {
            if (con->len >= RC_CONSOLE_LINE_MAX) {
                con->overflow = true;
            } else {
                con->line[con->len++] = b == '\t' ? ' ' : (char)b;
                rc_console_echo(con, &con->line[con->len - 1u], 1u);
            }
        } else {
            con->bad_char = true;
        }
    }
}
