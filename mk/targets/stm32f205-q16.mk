# STM32F205RG (Cortex-M3, no FPU, 1 MiB flash, 120 MHz) on the haac-servo
# board, Q16.16 core; both protocols and the stored parameters in flash
# sectors 10/11 (the F405's layout): the CANopen objects at -Os keep the
# image within 64 KiB (at -O2 it is 56 B over: docs/canopen.md, "Sizes").
ALIASES := cortex-m3-fixed
LABEL := STM32F205 Cortex-M3, Q16.16
CHIP := stm32f205
CHIP_DEFS := -DSTM32_CHIP=205
BOARD := haac-servo
CORE := cortex-m3
FPU :=
BACKEND := q16
CLOCK_MHZ := 120
DRIVERS := stm32/rcc stm32/usart stm32/bxcan stm32/tim stm32/spi_adxl345 stm32/iwdg stm32/gpio_power stm32/flash_nvm
CANOPEN := 1
CANOPEN_CFLAGS := -Os
CMOCKA := armv7-m
TEST_MACHINE := mps2-an385
BOOT_MACHINE := netduino2
BOOT_MACHINE_EXACT := 1
PORT_BENCH := f205
IRQ_PRIO := TIMEBASE=0 CAN=1 ACCEL=2 TICK=3
IRQ_HANDLERS := TIM5_IRQHandler=TIMEBASE CAN1_TX_IRQHandler=CAN CAN1_RX0_IRQHandler=CAN CAN1_SCE_IRQHandler=CAN EXTI4_IRQHandler=ACCEL TIM2_IRQHandler=TICK
STEP_GOAL := 1500
FLASH_BUDGET_KIB := 64
RAM_BUDGET_KIB := 16
# no trace: with it the image is 71 KiB, over the 64 KiB budget (docs/trace.md, "Sizes")
TRACE := 0
