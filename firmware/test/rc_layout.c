/* ringclimb — struct layouts for the Python bindings (see rc_layout.h). */
#include "rc_layout.h"

typedef struct {
    const char *type;
    uint32_t type_size;
    const char *field;
    uint32_t offset;
    uint32_t size;
} rc_layout_t;

#define RC_LAYOUT(T, f) \
    {#T, (uint32_t)sizeof(T), #f, (uint32_t)offsetof(T, f), (uint32_t)sizeof(((T *)0)->f)}

static const rc_layout_t rc_layout_table[] = {
    RC_LAYOUT(rc_robot_t, a_um),
    RC_LAYOUT(rc_robot_t, b_um),
    RC_LAYOUT(rc_robot_t, joint_radius_um),
    RC_LAYOUT(rc_robot_t, leg_min_um),
    RC_LAYOUT(rc_robot_t, leg_max_um),
    RC_LAYOUT(rc_robot_t, joint_angle_max_mdeg),
    RC_LAYOUT(rc_robot_t, cos_joint_max_q30),
    RC_LAYOUT(rc_robot_t, cond_max),
    RC_LAYOUT(rc_robot_t, sensor_radius_um),
    RC_LAYOUT(rc_robot_t, sensor_min_um),
    RC_LAYOUT(rc_robot_t, sensor_max_um),
    RC_LAYOUT(rc_robot_t, fit_max_radius_um),
    RC_LAYOUT(rc_pose_t, p_um),
    RC_LAYOUT(rc_pose_t, r),
    RC_LAYOUT(rc_ik_out_t, len_um),
    RC_LAYOUT(rc_ik_out_t, len_q8),
    RC_LAYOUT(rc_ik_out_t, leg),
    RC_LAYOUT(rc_fit_out_t, dx_um),
    RC_LAYOUT(rc_fit_out_t, dy_um),
    RC_LAYOUT(rc_fit_out_t, r_um),
    RC_LAYOUT(rc_fit_out_t, dx_q8),
    RC_LAYOUT(rc_fit_out_t, dy_q8),
    RC_LAYOUT(rc_fit_out_t, r_q8),
    RC_LAYOUT(rc_param_def_t, name),
    RC_LAYOUT(rc_param_def_t, min),
    RC_LAYOUT(rc_param_def_t, max),
    RC_LAYOUT(rc_param_def_t, def),
};

uint32_t rc_layout_count(void)
{
    return (uint32_t)(sizeof rc_layout_table / sizeof rc_layout_table[0]);
}

int rc_layout_get(uint32_t i, const char **type, uint32_t *type_size, const char **field,
                  uint32_t *offset, uint32_t *size)
{
    if (i >= rc_layout_count()) {
        return -1;
    }
    const rc_layout_t *e = &rc_layout_table[i];
    *type = e->type;
    *type_size = e->type_size;
    *field = e->field;
    *offset = e->offset;
    *size = e->size;
    return 0;
}
