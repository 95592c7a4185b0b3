/*
 * model_info.c - the backend-neutral model catalogue.
 *
 * arm2 (section III): l1 = 1.3 m, l2 = 1 m, m1 = 2.910 kg, m2 = 3.957 kg give
 *   p1 = (m1+m2) l1^2 = 11.6052, p2 = m2 l2^2 = 3.9570, p3 = m2 l1 l2 = 5.1441.
 *   Smallest effective inertias (over q2, from D of eq. 20):
 *   joint 1: det D / D22 >= p1 - p3^2/p2 = 4.918;
 *   joint 2: det D / D11 >= (p1 p2 - p3^2) / (p1 + p2 + 2 p3) = 0.7540.
 *   Rated torques: the paper's trajectory (eq. 23, 1 rad at 1 Hz) needs about
 *   1100 N m on joint 1 and 400 N m on joint 2 in steady state; the drive is
 *   rated [1500, 600] N m (a choice, docs/interpretation.md).
 * rig1 (section IV, docs/rig.md): output-side rigid model J q'' + b q' + g_r cos q = tau.
 *   J = 56.65 kg m^2 (Table 1: arm, counterweight) + N^2 J_motor = 121^2 x 1.5e-4
 *   = 2.20 kg m^2 (reducer ratio 121, a 1 kW servo motor's rotor) -> 58.85 kg m^2;
 *   b = 20 N m s/rad (reducer and bearing viscous friction, a choice);
 *   g_r = 18.5 N m (5 % of the arm's gravity moment 58.2 kg x 0.65 m x 9.8 left
 *   uncompensated by the counterweight, a choice). Rated torque: the RV-20E's
 *   peak start/stop torque 412 N m.
 */
#include <stddef.h>
#include "model_info.h"

const model_info_t model_info_table[MODEL_COUNT] = {
    {"arm2", 2, 3, {11.6052f, 3.9570f, 5.1441f}, {4.918f, 0.7540f}, {1500.0f, 600.0f}},
    {"arm2-printed", 2, 3, {11.6052f, 3.9570f, 5.1441f}, {4.918f, 0.7540f}, {1500.0f, 600.0f}},
    {"rig1", 1, 3, {58.85f, 20.0f, 18.5f}, {58.85f}, {412.0f}},
};

const model_info_t *model_info(model_id_t id)
{
    if ((unsigned)id >= (unsigned)MODEL_COUNT) {
        return NULL;
    }
    return &model_info_table[id];
}
