/*
 * ctrl_pdac.c - case 1, PD approximation-based control (PD-AC):
 *   tau  = -Kp e - Kd edot + D^ qd_ddot + C^ qd_dot + G^
 *        = -Kp e - Kd edot + Phi(q, qdot, qd_dot, qd_ddot) P^
 *   P^'  = -gain Phi^T(q, qdot, qd_dot, qd_ddot) edot
 * (the paper prints the regressor's last two arguments swapped; the
 * compensation term fixes their roles: v = qd_dot, a = qd_ddot).
 */
#include <stddef.h>
#include "ctrl_law.h"

/* The law's two instances and pdac_step (ctrl_law_inst.h). */
#define CTRL_INST_NAME pdac
#define CTRL_INST_KIND CTRL_PDAC
#define CTRL_INST_LAW "ctrl_pdac_law.h"
#include "ctrl_law_inst.h"
