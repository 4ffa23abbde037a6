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

#include "rc_nv.h"

#define NV_FILE_BANK_SIZE 4096u
#define NV_FILE_SIZE (2u * NV_FILE_BANK_SIZE)

typedef struct {
    int fd;
    rc_nv_io_t io;
} nv_file_t;

/* Open the storage file; a missing one is created erased (all 0xFF, via a temporary file and a
 * rename, so a cut leaves no half-made file).  0, or -1 with a message in err: not a file,
 * unreadable, or of the wrong size (such a file is never modified). */
int nv_file_open(nv_file_t *f, const char *path, char *err, unsigned errlen);

void nv_file_close(nv_file_t *f);

#endif
