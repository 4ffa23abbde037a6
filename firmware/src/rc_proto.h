/* ringclimb firmware core — the protocol's enumerations, shared by the node and the gait.
 *
 * Every value table of protocol/ringclimb.dbc (node states RC_ST_*, commands RC_CMD_*, command
 * results RC_RES_*, parameter status RC_PST_*, rejection reasons RC_REJ_*, clamp states
 * RC_CLAMP_*, fault codes RC_FC_*, ...) and the heartbeat's fault bits RC_FAULT_* are generated
 * from the DBC into rc_proto_enums.h (protocol/generate.py, `make protocol`); the same tables
 * give the host's protocol/enums.py.  Change them in the DBC, never here. */
#ifndef RC_PROTO_H
#define RC_PROTO_H

#include "rc_types.h"

#include "rc_proto_enums.h"

#endif
