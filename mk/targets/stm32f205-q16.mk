# STM32F205RG (Cortex-M3, no FPU, 1 MiB flash, 120 MHz) on the haac-servo
# board, Q16.16 core; both protocols, the stored parameters and the slots in
# the F405's flash layout (flash_layout.h); everything at -O2 (the slot's
# budget, not 64 KiB: docs/mcu.md "Flash layout").
ALIASES := cortex-m3-fixed
LABEL := STM32F205 Cortex-M3, Q16.16
CHIP := stm32f205
CHIP_DEFS := -DSTM32_CHIP=205
BOARD := haac-servo
CORE := cortex-m3
FPU :=
BACKEND := q16
CLOCK_MHZ := 120
DRIVERS := stm32/rcc stm32/usart stm32/bxcan stm32/tim stm32/spi_adxl345 stm32/iwdg stm32/gpio_power stm32/flash_nvm stm32/flash_slot
CANOPEN := 1
CMOCKA := armv7-m
TEST_MACHINE := mps2-an385
BOOT_MACHINE := netduino2
BOOT_MACHINE_EXACT := 1
PORT_BENCH := f205
IRQ_PRIO := TIMEBASE=0 CAN=1 ACCEL=2 TICK=3
IRQ_HANDLERS := TIM5_IRQHandler=TIMEBASE CAN1_TX_IRQHandler=CAN CAN1_RX0_IRQHandler=CAN CAN1_SCE_IRQHandler=CAN EXTI4_IRQHandler=ACCEL TIM2_IRQHandler=TICK
STEP_GOAL := 1500
IMAGE_BOARD_ID := 0x02050001
RAM_BUDGET_KIB := 16
# the trace: 1,280 B (8 channels x 40 samples, or 1 x 320), the post-mortem record's last 16
# periods in no-init RAM: what the 16 KiB budget leaves beside the update's RAM code
# (docs/trace.md, "Sizes"; docs/update.md "Data during the erase")
TRACE := 1
TRACE_WORDS := 320
TRACE_PM_SLOTS := 16
# the update's data during a slot's erase, in SRAM (no CCM): 64 KiB beside the 16 KiB budget (docs/update.md "Data during the erase")
UPDATE_HOLD_KIB := 64
