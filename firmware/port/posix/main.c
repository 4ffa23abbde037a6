/* ringclimb firmware as a Linux process (the POSIX port): command-line options, the console on
 * stdin/stdout.  One process stands in for one ring microcontroller. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rc_console.h"
#include "rc_robot.h"

static void stdout_write(void *ctx, const char *data, size_t len)
{
    (void)ctx;
    size_t off = 0;
    while (off < len) {
        ssize_t n = write(STDOUT_FILENO, data + off, len - off);
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            exit(1); /* stdout gone: nothing sensible left to do */
        }
        off += (size_t)n;
    }
}

static void usage(FILE *f)
{
    fprintf(f, "usage: ringfw --console stdio\n"
               "  --console stdio   serve the console on stdin/stdout (exit 0 at end of input)\n");
}

int main(int argc, char **argv)
{
    const char *console = NULL;
    for (int i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--console") == 0 && i + 1 < argc) {
            console = argv[++i];
        } else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            return 0;
        } else {
            fprintf(stderr, "ringfw: unknown or incomplete option '%s'\n", argv[i]);
            usage(stderr);
            return 2;
        }
    }
    if (console == NULL || strcmp(console, "stdio") != 0) {
        fprintf(stderr, "ringfw: --console stdio is required\n");
        usage(stderr);
        return 2;
    }
    rc_robot_t robot;
    rc_robot_default(&robot);
    rc_console_t con;
    rc_console_init(&con, &robot, stdout_write, NULL, "\n");
    uint8_t buf[512];
    for (;;) {
        ssize_t n = read(STDIN_FILENO, buf, sizeof buf);
        if (n == 0) {
            break;
        }
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            perror("ringfw: stdin");
            return 1;
        }
        rc_console_feed(&con, buf, (size_t)n);
    }
    return 0;
}
