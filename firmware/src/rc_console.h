/* ringclimb firmware core — the serial console: line editing and human commands.
 *
 * Bytes go in through rc_console_feed; every complete non-empty line produces exactly one reply
 * line through the write callback.  Printable ASCII is collected, backspace/DEL erase, CR or LF
 * (or CRLF) end a line, tab counts as a space.  Lines longer than RC_CONSOLE_LINE_MAX and lines
 * containing other control bytes are answered with an error and otherwise ignored.
 *
 * Line editing (RC_CONSOLE_EDIT, on unless a build turns it off): Ctrl-C drops the line typed so
 * far, and the escape sequences of a terminal's keys (arrows, Home, F1: ESC [ ... final byte,
 * ESC O x) are ignored.  With `echo` set by the port (a terminal: the POSIX port's pty) and in
 * human mode, the console echoes what is typed: each character, backspace as "\b \b", "^C" and
 * the end of line; in machine mode it never echoes.
 * Legs are numbered 1..6 and sensors 1..3 in console text.
 *
 * Machine mode (`crc on`): every reply line ends in "*XXXX", the CRC-16/IBM-3740 in upper-case
 * hex of the text before the '*', and every command must end in its own "*XXXX" (else `err crc`,
 * and the command is not executed).  `crc off` (itself carrying a CRC) returns to human mode.
 */
#ifndef RC_CONSOLE_H
#define RC_CONSOLE_H

#include "rc_node.h"
#include "rc_text.h"

#ifndef RC_CONSOLE_EDIT
#define RC_CONSOLE_EDIT 1
#endif

#define RC_CONSOLE_LINE_MAX 120
#define RC_CONSOLE_ARGS_MAX 8

typedef void (*rc_console_write_fn)(void *ctx, const char *data, size_t len);

typedef struct {
    char line[RC_CONSOLE_LINE_MAX + 1];
    size_t len;
    bool overflow;   /* the current line exceeded RC_CONSOLE_LINE_MAX */
    bool bad_char;   /* the current line contained a control byte */
    bool after_cr;   /* swallow the LF of a CRLF */
    bool echo;       /* echo typed bytes in human mode (set by the port, off after init) */
    uint8_t esc;     /* inside a key's escape sequence: 1 after ESC, 2 in CSI, 3 after ESC O */
    const char *eol; /* "\n" or "\r\n" */
    bool machine;      /* machine mode: CRC on every line */
    bool machine_next; /* the mode after the current reply */
    rc_node_t *node;
    rc_console_write_fn write;
    void *write_ctx;
    rc_text_t reply; /* the reply being built (kept here, off the stack) */
    uint32_t lines_ok;
    uint32_t lines_rejected;
} rc_console_t;

void rc_console_init(rc_console_t *con, rc_node_t *node, rc_console_write_fn write,
                     void *write_ctx, const char *eol);

void rc_console_feed(rc_console_t *con, const uint8_t *data, size_t len);

/* Execute one complete line (no terminator) and write its reply. */
void rc_console_line(rc_console_t *con, const char *line);

#endif
