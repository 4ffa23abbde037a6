/* Parameter persistence for the POSIX port (see params_file.h). */
#include "params_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int params_file_load(const char *path, rc_params_t *params, char *err, unsigned errlen)
{
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        if (errno == ENOENT) {
            return 0;
        }
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    rc_params_t trial = *params;
    char line[256];
    int lineno = 0;
    while (fgets(line, sizeof line, f) != NULL) {
        ++lineno;
        size_t n = strlen(line);
        if (n == sizeof line - 1 && line[n - 1] != '\n') {
            snprintf(err, errlen, "%s:%d: line too long", path, lineno);
            fclose(f);
            return -1;
        }
        while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r' || line[n - 1] == ' ')) {
            line[--n] = '\0';
        }
        char *p = line;
        while (*p == ' ') {
            ++p;
        }
        if (*p == '\0' || *p == '#') {
            continue;
        }
        char *eq = strchr(p, '=');
        if (eq == NULL) {
            snprintf(err, errlen, "%s:%d: expected name=value", path, lineno);
            fclose(f);
            return -1;
        }
        *eq = '\0';
        char *name_end = eq;
        while (name_end > p && name_end[-1] == ' ') {
            *--name_end = '\0';
        }
        char *val = eq + 1;
        while (*val == ' ') {
            ++val;
        }
        int index = rc_param_find_name(p);
        if (index < 0) {
            snprintf(err, errlen, "%s:%d: unknown parameter '%s'", path, lineno, p);
            fclose(f);
            return -1;
        }
        char *end = NULL;
        errno = 0;
        long long v = strtoll(val, &end, 10);
        if (*val == '\0' || *end != '\0' || errno != 0 || v < INT32_MIN || v > INT32_MAX) {
            snprintf(err, errlen, "%s:%d: '%s' is not an integer", path, lineno, val);
            fclose(f);
            return -1;
        }
        const rc_param_def_t *d = rc_param_def(index);
        if (v < d->min || v > d->max) {
            snprintf(err, errlen, "%s:%d: %s=%lld outside %ld..%ld", path, lineno, d->name, v,
                     (long)d->min, (long)d->max);
            fclose(f);
            return -1;
        }
        trial.v[index] = (int32_t)v;
    }
    fclose(f);
    if (rc_params_check(&trial) != RC_OK) {
        snprintf(err, errlen, "%s: values are inconsistent (a minimum not below its maximum)",
                 path);
        return -1;
    }
    *params = trial;
    return 0;
}

int params_file_store(const char *path, const rc_params_t *params)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) {
        return -1;
    }
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) {
        return -1;
    }
    FILE *f = fdopen(fd, "w");
    if (f == NULL) {
        close(fd);
        return -1;
    }
    fprintf(f, "# ringclimb node parameters (written by the firmware)\n");
    for (int i = 0; i < (int)RC_PARAM_COUNT; ++i) {
        fprintf(f, "%s=%ld\n", rc_param_def(i)->name, (long)params->v[i]);
    }
    if (fflush(f) != 0 || fsync(fd) != 0) {
        fclose(f);
        unlink(tmp);
        return -1;
    }
    if (fclose(f) != 0 || rename(tmp, path) != 0) {
        unlink(tmp);
        return -1;
    }
    params_file_sync_dir(path);
    return 0;
}

void params_file_sync_dir(const char *path)
{
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash != NULL) {
        *slash = '\0';
    } else {
        strcpy(dir, ".");
    }
    int dfd = open(dir[0] != '\0' ? dir : "/", O_RDONLY);
    if (dfd >= 0) {
        (void)fsync(dfd);
        close(dfd);
    }
}
