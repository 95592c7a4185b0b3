/* cycles.c - SysTick as a free-running cycle counter (cycles.h). */
#include "cortex_m.h"
#include "cycles.h"

void port_cycles_init(void)
{
    reg_write(SYSTICK_CSR, 0u);
    reg_write(SYSTICK_RVR, 0x00FFFFFFu);
    reg_write(SYSTICK_CVR, 0u);
    reg_write(SYSTICK_CSR, SYSTICK_CSR_CLKSOURCE | SYSTICK_CSR_ENABLE);
}
