/* Non-volatile parameter storage for the POSIX port (see nv_file.h). */
#include "nv_file.h"
#include "params_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int nv_file_pwrite(int fd, const uint8_t *data, size_t len, off_t off)
{
    while (len > 0) {
        ssize_t n = pwrite(fd, data, len, off);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n <= 0) {
            return -1;
        }
        data += n;
        len -= (size_t)n;
        off += n;
    }
    return 0;
}

static int nv_file_erase(void *ctx, uint8_t bank)
{
    nv_file_t *f = ctx;
    uint8_t ff[NV_FILE_BANK_SIZE];
    memset(ff, 0xFF, sizeof ff);
    if (f->read_only || bank > 1u || nv_file_pwrite(f->fd, ff, sizeof ff, (off_t)bank * NV_FILE_BANK_SIZE) != 0) {
        return -1;
    }
    return fdatasync(f->fd) == 0 ? 0 : -1;
}

static int nv_file_program(void *ctx, uint8_t bank, uint32_t off, const uint8_t *data,
                           uint32_t len)
{
    nv_file_t *f = ctx;
    if (f->read_only || bank > 1u || off > NV_FILE_BANK_SIZE || len > NV_FILE_BANK_SIZE - off ||
        nv_file_pwrite(f->fd, data, len, (off_t)bank * NV_FILE_BANK_SIZE + off) != 0) {
        return -1;
    }
    return fdatasync(f->fd) == 0 ? 0 : -1;
}

static int nv_file_read(void *ctx, uint8_t bank, uint32_t off, uint8_t *data, uint32_t len)
{
    nv_file_t *f = ctx;
    if (bank > 1u || off > NV_FILE_BANK_SIZE || len > NV_FILE_BANK_SIZE - off) {
        return -1;
    }
    off_t at = (off_t)bank * NV_FILE_BANK_SIZE + off;
    if (at + (off_t)len > f->size) {
        return -1; /* past the end of a truncated file */
    }
    while (len > 0) {
        ssize_t n = pread(f->fd, data, len, at);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n <= 0) {
            return -1; /* an error, or the file shrank under us */
        }
        data += n;
        len -= (uint32_t)n;
        at += n;
    }
    return 0;
}

static int nv_file_create(const char *path, char *err, unsigned errlen)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) {
        snprintf(err, errlen, "%s: path too long", path);
        return -1;
    }
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot create: %s", tmp, strerror(errno));
        return -1;
    }
    uint8_t ff[NV_FILE_SIZE];
    memset(ff, 0xFF, sizeof ff);
    if (nv_file_pwrite(fd, ff, sizeof ff, 0) != 0 || fsync(fd) != 0) {
        snprintf(err, errlen, "%s: cannot write: %s", tmp, strerror(errno));
        close(fd);
        unlink(tmp);
        return -1;
    }
    close(fd);
    if (rename(tmp, path) != 0) {
        snprintf(err, errlen, "%s: cannot create: %s", path, strerror(errno));
        unlink(tmp);
        return -1;
    }
    params_file_sync_dir(path); /* make the rename durable */
    return 0;
}

/* A text name=value file (the former format) starts with a letter or '#'. */
static bool nv_file_looks_text(int fd)
{
    char b[64];
    ssize_t n = pread(fd, b, sizeof b, 0);
    if (n <= 0) {
        return false;
    }
    for (ssize_t i = 0; i < n; ++i) {
        unsigned char c = (unsigned char)b[i];
        if (c != '\n' && c != '\r' && c != '\t' && (c < 0x20u || c > 0x7Eu)) {
            return false;
        }
    }
    return true;
}

int nv_file_open(nv_file_t *f, const char *path, char *err, unsigned errlen)
{
    int rc = NV_FILE_OK;
    f->read_only = false;
    f->size = 0;
    f->fd = open(path, O_RDWR);
    if (f->fd < 0 && errno == ENOENT) {
        if (nv_file_create(path, err, errlen) != 0) {
            return NV_FILE_UNUSABLE;
        }
        f->fd = open(path, O_RDWR);
    }
    if (f->fd < 0 && (errno == EACCES || errno == EROFS || errno == EPERM)) {
        int why = errno;
        f->fd = open(path, O_RDONLY);
        if (f->fd >= 0) {
            f->read_only = true;
            rc = NV_FILE_DEGRADED;
            snprintf(err, errlen, "%s: read-only (%s): parameter changes cannot be stored", path,
                     strerror(why));
        }
    }
    if (f->fd < 0) {
        snprintf(err, errlen, "%s: cannot be read: %s", path, strerror(errno));
        return NV_FILE_UNUSABLE;
    }
    struct stat st;
    if (fstat(f->fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s: not a regular file", path);
        nv_file_close(f);
        return NV_FILE_UNUSABLE;
    }
    f->size = st.st_size;
    if (st.st_size != (off_t)NV_FILE_SIZE) {
        bool text = nv_file_looks_text(f->fd);
        f->read_only = true;
        rc = NV_FILE_DEGRADED;
        snprintf(err, errlen,
                 "%s: %lld bytes, a parameter store is exactly %u bytes (two %u-byte banks)%s",
                 path, (long long)st.st_size, NV_FILE_SIZE, NV_FILE_BANK_SIZE,
                 text ? "; this looks like a name=value text file: load it with --params-import"
                      : "; its banks are read as far as they go, the file is left unchanged");
    }
    f->io.ctx = f;
    f->io.bank_size = NV_FILE_BANK_SIZE;
    f->io.erase = nv_file_erase;
    f->io.program = nv_file_program;
    f->io.read = nv_file_read;
    return rc;
}

void nv_file_close(nv_file_t *f)
{
    if (f->fd >= 0) {
        close(f->fd);
        f->fd = -1;
    }
}
