/* Non-volatile parameter storage for the POSIX port: the two banks of rc_nv.h as two fixed
 * regions of one file (NV_FILE_BANK_SIZE bytes each, the file exactly NV_FILE_SIZE bytes).
 *
 * What is atomic, honestly: nothing here relies on a write being atomic.  Each storage call is
 * a pwrite in place followed by fdatasync, so it is on the medium, and in order, before the next
 * call starts (that is the only property rc_nv needs: a commit marker reaches the medium after
 * the record it commits).  A power cut inside a pwrite may leave any part of that region torn;
 * the banks are 4 KiB-aligned regions of their own, so a torn page of one bank never touches the
 * other (assuming the file system and the device do not rewrite neighbouring pages, which a
 * copy-on-write file system does not and an ordinary journalled one in data=ordered mode does
 * not for in-place overwrites of allocated blocks). */
#ifndef NV_FILE_H
#define NV_FILE_H

#include <sys/types.h>

#include "rc_nv.h"

#define NV_FILE_BANK_SIZE 4096u
#define NV_FILE_SIZE (2u * NV_FILE_BANK_SIZE)

typedef struct {
    int fd;
    bool read_only; /* reads only: writes fail (RC_NV_ERR_IO), the file is never modified */
    off_t size;     /* bytes in the file: reads past its end fail (the bank reads as unreadable) */
    rc_nv_io_t io;
} nv_file_t;

enum {
    NV_FILE_OK = 0,        /* read and write */
    NV_FILE_DEGRADED = 1,  /* readable, never written: read-only, or of the wrong size */
    NV_FILE_UNUSABLE = -1, /* cannot be read at all: no storage */
};

/* Open the storage file; a missing one is created erased (all 0xFF, via a temporary file and a
 * rename, so a cut leaves no half-made file).  NV_FILE_OK; NV_FILE_DEGRADED with the reason in
 * err (a read-only file or directory, a file of the wrong size — truncated, oversized, a text
 * file —: its banks are read as far as they exist, and it is never modified); or
 * NV_FILE_UNUSABLE with the reason in err (unreadable, not a regular file, not creatable).
 * The node boots in every case: on the best valid bank, or on defaults with a fault. */
int nv_file_open(nv_file_t *f, const char *path, char *err, unsigned errlen);

void nv_file_close(nv_file_t *f);

#endif
