# STM32F405RG (Cortex-M4F, 168 MHz) on the haac-servo board, float core.
# One file per target: mk/targets.mk loads it for the build, mk/targets.py
# for the scripts (docs/mcu.md, "Targets").
ALIASES := stm32f4
LABEL := STM32F405 Cortex-M4F, float
CHIP := stm32f405
CHIP_DEFS := -DSTM32_CHIP=405
BOARD := haac-servo
CORE := cortex-m4
FPU := fpv4-sp-d16
BACKEND := f32
CLOCK_MHZ := 168
DRIVERS := stm32/rcc stm32/usart stm32/bxcan stm32/tim stm32/spi_adxl345 stm32/iwdg stm32/gpio_power stm32/flash_nvm stm32/flash_slot
CANOPEN := 1
CMOCKA := armv7e-m+fp
TEST_MACHINE := mps2-an386
BOOT_MACHINE := netduinoplus2
BOOT_MACHINE_EXACT := 1
PORT_BENCH := f405
IRQ_PRIO := TIMEBASE=0 CAN=1 ACCEL=2 TICK=3
IRQ_HANDLERS := TIM5_IRQHandler=TIMEBASE CAN1_TX_IRQHandler=CAN CAN1_RX0_IRQHandler=CAN CAN1_SCE_IRQHandler=CAN EXTI4_IRQHandler=ACCEL TIM2_IRQHandler=TICK
STEP_GOAL := 1000
IMAGE_BOARD_ID := 0x04050001
# 16 KiB + the update's 3 KiB more of main stack (docs/mcu.md, "Memory map")
RAM_BUDGET_KIB := 20
# the trace: 4 KiB (8 channels x 128 samples), the post-mortem record's last 32 periods
# in no-init RAM (1.4 KiB): docs/trace.md, "Sizes"
TRACE := 1
TRACE_WORDS := 1024
TRACE_PM_SLOTS := 32
# the update's data during a slot's erase: the whole CCM RAM (docs/update.md "Data during the erase")
UPDATE_HOLD_KIB := 64
