/* ringclimb firmware core — serial console (see rc_console.h). */
#include "rc_console.h"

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

static const rc_command_t rc_commands[] = {
    {"help", "help", rc_cmd_help},
    {"ik", "ik <x_mm> <y_mm> <z_mm> <roll_deg> <pitch_deg> <yaw_deg>", rc_cmd_ik},
    {"fit", "fit <d1_mm> <d2_mm> <d3_mm>", rc_cmd_fit},
};

#define RC_N_COMMANDS (sizeof rc_commands / sizeof rc_commands[0])

static void rc_usage(const rc_command_t *cmd, rc_text_t *reply)
{
    rc_text_str(reply, "err usage: ");
    rc_text_str(reply, cmd->usage);
}

static void rc_cmd_help(rc_console_t *con, int argc, char **argv, rc_text_t *reply)
{
    (void)con;
    (void)argv;
    if (argc != 1) {
        rc_usage(&rc_commands[0], reply);
        return;
    }
    rc_text_str(reply, "ok commands:");
    for (size_t i = 0; i < RC_N_COMMANDS; ++i) {
        rc_text_str(reply, i == 0u ? " " : " | ");
        rc_text_str(reply, rc_commands[i].usage);
    }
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
        rc_usage(&rc_commands[1], reply);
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
    int rc = rc_ik(con->robot, &pose, &ik);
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
        rc_text_int(reply, rc == RC_ERR_LEG_SHORT ? con->robot->leg_min_um : con->robot->leg_max_um);
        return;
    case RC_ERR_JOINT_A:
    case RC_ERR_JOINT_B:
        rc_text_str(reply, rc == RC_ERR_JOINT_A ? "err joint_angle_a leg=" : "err joint_angle_b leg=");
        rc_text_int(reply, ik.leg + 1);
        rc_text_str(reply, " max_deg=");
        rc_text_fixed(reply, con->robot->joint_angle_max_mdeg, 3u);
        return;
    case RC_ERR_SINGULAR:
        rc_text_str(reply, "err singular cond_max=");
        rc_text_int(reply, con->robot->cond_max);
        return;
    default:
        rc_text_str(reply, "err out_of_range pose");
        return;
    }
}

static void rc_cmd_fit(rc_console_t *con, int argc, char **argv, rc_text_t *reply)
{
    if (argc != 4) {
        rc_usage(&rc_commands[2], reply);
        return;
    }
    int32_t d_um[RC_SENSORS];
    for (int i = 0; i < RC_SENSORS; ++i) {
        int64_t v;
        if (rc_parse_fixed(argv[i + 1], 3u, &v) != RC_OK) {
            rc_bad_number(reply, i + 1, argv[i + 1]);
            return;
        }
        if (v < con->robot->sensor_min_um || v > con->robot->sensor_max_um) {
            rc_text_str(reply, "err reading_out_of_range sensor=");
            rc_text_int(reply, i + 1);
            rc_text_str(reply, " min_mm=");
            rc_text_fixed(reply, con->robot->sensor_min_um, 3u);
            rc_text_str(reply, " max_mm=");
            rc_text_fixed(reply, con->robot->sensor_max_um, 3u);
            return;
        }
        d_um[i] = (int32_t)v;
    }
    rc_fit_out_t fit;
    int rc = rc_fit_circle3(con->robot, d_um, &fit);
    if (rc == RC_OK) {
        rc_text_str(reply, "ok dx_um=");
        rc_text_int(reply, fit.dx_um);
        rc_text_str(reply, " dy_um=");
        rc_text_int(reply, fit.dy_um);
        rc_text_str(reply, " r_um=");
        rc_text_int(reply, fit.r_um);
    } else if (rc == RC_ERR_DEGENERATE) {
        rc_text_str(reply, "err degenerate points are (nearly) collinear max_radius_mm=");
        rc_text_fixed(reply, con->robot->fit_max_radius_um, 3u);
    } else {
        rc_text_str(reply, "err reading_out_of_range");
    }
}

void rc_console_init(rc_console_t *con, const rc_robot_t *robot, rc_console_write_fn write,
                     void *write_ctx, const char *eol)
{
    con->len = 0;
    con->overflow = false;
    con->bad_char = false;
    con->after_cr = false;
    con->eol = eol;
    con->robot = robot;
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
    rc_text_t reply;
    rc_text_clear(&reply);
    size_t i = 0;
    while (i < n) {
        while (i < n && rc_is_space(buf[i])) {
            buf[i++] = '\0';
        }
        if (i >= n) {
            break;
        }
        if (argc == RC_CONSOLE_ARGS_MAX) {
            rc_text_str(&reply, "err too_many_arguments max=");
            rc_text_int(&reply, RC_CONSOLE_ARGS_MAX);
            rc_console_emit(con, &reply);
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
    for (size_t k = 0; k < RC_N_COMMANDS; ++k) {
        if (rc_str_eq(argv[0], rc_commands[k].name)) {
            rc_commands[k].run(con, argc, argv, &reply);
            rc_console_emit(con, &reply);
            return;
        }
    }
    rc_text_str(&reply, "err unknown command '");
    rc_text_str(&reply, argv[0]);
    rc_text_str(&reply, "' (try help)");
    rc_console_emit(con, &reply);
}

static void rc_console_end_line(rc_console_t *con)
{
    rc_text_t reply;
    rc_text_clear(&reply);
    if (con->overflow) {
        rc_text_str(&reply, "err line_too_long max=");
        rc_text_int(&reply, RC_CONSOLE_LINE_MAX);
        rc_console_emit(con, &reply);
    } else if (con->bad_char) {
        rc_text_str(&reply, "err bad_character (printable ASCII only)");
        rc_console_emit(con, &reply);
    } else {
        con->line[con->len] = '\0';
        rc_console_line(con, con->line);
    }
    con->len = 0;
    con->overflow = false;
    con->bad_char = false;
}

void rc_console_feed(rc_console_t *con, const uint8_t *data, size_t len)
{
    for (size_t i = 0; i < len; ++i) {
        uint8_t b = data[i];
        bool was_cr = con->after_cr;
        con->after_cr = false;
        if (b == '\r' || b == '\n') {
            if (b == '\n' && was_cr) {
                continue; /* second half of CRLF */
            }
            con->after_cr = b == '\r';
            rc_console_end_line(con);
        } else if (b == 0x08u || b == 0x7Fu) {
            if (con->len > 0u && !con->overflow) {
                con->len--;
            }
        } else if (b == '\t' || (b >= 0x20u && b <= 0x7Eu)) {
            if (con->len >= RC_CONSOLE_LINE_MAX) {
                con->overflow = true;
            } else {
                con->line[con->len++] = b == '\t' ? ' ' : (char)b;
            }
        } else {
            con->bad_char = true;
        }
    }
}
