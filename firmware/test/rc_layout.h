/* ringclimb — the layout of the structs that Python mirrors with ctypes (hil/core*.py) or reads
 * through a pointer (rc_param_def_t): sizeof each struct, offsetof and sizeof each field, for the
 * test library only (never linked into a node image).  tests/test_facts.py compares it with the
 * ctypes definitions. */
#ifndef RC_LAYOUT_H
#define RC_LAYOUT_H

#include "rc_fit.h"
#include "rc_ik.h"
#include "rc_params.h"

/* Number of entries: one per field of every listed struct. */
uint32_t rc_layout_count(void);

/* Entry i: the struct's name and size, the field's name, offset and size.  Returns 0, or -1 when
 * i >= rc_layout_count() (nothing written). */
int rc_layout_get(uint32_t i, const char **type, uint32_t *type_size, const char **field,
                  uint32_t *offset, uint32_t *size);

#endif
