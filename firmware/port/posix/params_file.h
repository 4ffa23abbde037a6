/* Parameters as a text file of `name=value` lines, for ringfw --params-import and
 * --params-export (the node's own store is nv_file.h).
 * Loading validates every line (unknown names, bad numbers, out-of-range or inconsistent values
 * are errors naming the line); storing writes a temporary file, fsyncs it and renames it over
 * the old one, so a power cut leaves either the old or the new file, never a torn one. */
#ifndef PARAMS_FILE_H
#define PARAMS_FILE_H

#include "rc_params.h"

/* 0, or -1 with a message in err.  A missing file is not an error (defaults stay). */
int params_file_load(const char *path, rc_params_t *params, char *err, unsigned errlen);

int params_file_store(const char *path, const rc_params_t *params);

/* fsync the directory holding path, so a rename into it survives a power cut. */
void params_file_sync_dir(const char *path);

#endif
