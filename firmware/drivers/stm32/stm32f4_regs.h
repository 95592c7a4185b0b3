/*
 * stm32f4_regs.h - the STM32F4/F2 registers the drivers touch, written from the
 * reference manuals (RM0090 rev 19 for STM32F405/407; RM0033 for the
 * STM32F205/207, whose peripherals used here have the same addresses and bit
 * positions) and the ARMv7-M Architecture Reference Manual for the core
 * peripherals. No vendor header is used. Only what the port needs is named;
 * addresses are byte addresses, bit positions are given as shifts/masks.
 *
 * Access through mmio.h. Register code stays inside firmware/drivers/stm32,
 * firmware/boards and firmware/port/cortex-m.
 */
#ifndef HAAC_STM32F4_REGS_H
#define HAAC_STM32F4_REGS_H

#include <stdint.h>
#include "mmio.h"
#include "cortex_m.h"

/* ---- memory map (RM0090 section 2.3) ---- */
#define APB1_BASE 0x40000000u
#define APB2_BASE 0x40010000u
#define AHB1_BASE 0x40020000u

/* ---- RCC (RM0090 section 7.3) ---- */
#define RCC_BASE 0x40023800u
#define RCC_CR (RCC_BASE + 0x00u)
#define RCC_CR_HSION (1u << 0)
#define RCC_CR_HSIRDY (1u << 1)
#define RCC_CR_HSEON (1u << 16)
#define RCC_CR_HSERDY (1u << 17)
#define RCC_CR_HSEBYP (1u << 18)
#define RCC_CR_CSSON (1u << 19)
#define RCC_CR_PLLON (1u << 24)
#define RCC_CR_PLLRDY (1u << 25)
#define RCC_PLLCFGR (RCC_BASE + 0x04u)
#define RCC_PLLCFGR_PLLM_SHIFT 0u  /* 2..63: VCO input = source / M (1..2 MHz) */
#define RCC_PLLCFGR_PLLN_SHIFT 6u  /* VCO = input x N (F4: 50..432, F2: 192..432) */
#define RCC_PLLCFGR_PLLP_SHIFT 16u /* 0: /2, 1: /4, 2: /6, 3: /8 */
#define RCC_PLLCFGR_PLLSRC_HSE (1u << 22)
#define RCC_PLLCFGR_PLLQ_SHIFT 24u /* 2..15: USB/SDIO clock = VCO / Q */
#define RCC_CFGR (RCC_BASE + 0x08u)
#define RCC_CFGR_SW_MASK 0x3u
#define RCC_CFGR_SW_HSI 0x0u
#define RCC_CFGR_SW_HSE 0x1u
#define RCC_CFGR_SW_PLL 0x2u
#define RCC_CFGR_SWS_SHIFT 2u
#define RCC_CFGR_HPRE_SHIFT 4u  /* AHB prescaler, 0xxx: /1 */
#define RCC_CFGR_PPRE1_SHIFT 10u /* APB1: 0xx /1, 100 /2, 101 /4, 110 /8, 111 /16 */
#define RCC_CFGR_PPRE2_SHIFT 13u /* APB2: same coding */
#define RCC_CIR (RCC_BASE + 0x0Cu)
#define RCC_AHB1ENR (RCC_BASE + 0x30u)
#define RCC_AHB1ENR_GPIOAEN (1u << 0)
#define RCC_AHB1ENR_GPIOBEN (1u << 1)
#define RCC_AHB1ENR_GPIOCEN (1u << 2)
/* the clock enable of the GPIO port at base address b (ports 0x400 apart) */
#define RCC_AHB1ENR_GPIOEN(b) (1u << (((b) - GPIOA_BASE) / 0x400u))
#define RCC_APB1ENR (RCC_BASE + 0x40u)
#define RCC_APB1ENR_TIM2EN (1u << 0)
#define RCC_APB1ENR_TIM5EN (1u << 3)
#define RCC_APB1ENR_CAN1EN (1u << 25)
#define RCC_APB1ENR_PWREN (1u << 28)
#define RCC_APB2ENR (RCC_BASE + 0x44u)
#define RCC_APB2ENR_USART1EN (1u << 4)
#define RCC_APB2ENR_SPI1EN (1u << 12)
#define RCC_APB2ENR_SYSCFGEN (1u << 14)
#define RCC_CSR (RCC_BASE + 0x74u)
#define RCC_CSR_LSION (1u << 0)
#define RCC_CSR_LSIRDY (1u << 1)
#define RCC_CSR_RMVF (1u << 24)   /* write 1: clear the reset flags below */
#define RCC_CSR_BORRSTF (1u << 25)
#define RCC_CSR_PINRSTF (1u << 26)
#define RCC_CSR_PORRSTF (1u << 27)
#define RCC_CSR_SFTRSTF (1u << 28)
#define RCC_CSR_IWDGRSTF (1u << 29)
#define RCC_CSR_WWDGRSTF (1u << 30)
#define RCC_CSR_LPWRRSTF (1u << 31)

/* ---- PWR (RM0090 section 5.4): regulator voltage scale 1 for 168 MHz ---- */
#define PWR_BASE 0x40007000u
#define PWR_CR (PWR_BASE + 0x00u)
#define PWR_CR_VOS (1u << 14) /* STM32F405/407: 1 = scale 1 mode */

/* ---- embedded flash interface (RM0090 section 3.9) ---- */
#define FLASH_R_BASE 0x40023C00u
#define FLASH_ACR (FLASH_R_BASE + 0x00u)
#define FLASH_ACR_LATENCY_MASK 0x7u
#define FLASH_ACR_PRFTEN (1u << 8)
#define FLASH_ACR_ICEN (1u << 9)
#define FLASH_ACR_DCEN (1u << 10)

/* ---- GPIO (RM0090 section 8.4) ---- */
#define GPIOA_BASE (AHB1_BASE + 0x0000u)
#define GPIOB_BASE (AHB1_BASE + 0x0400u)
#define GPIOC_BASE (AHB1_BASE + 0x0800u)
#define GPIO_MODER(port) ((port) + 0x00u)   /* 2 bits/pin: 00 in, 01 out, 10 AF, 11 analog */
#define GPIO_OTYPER(port) ((port) + 0x04u)
#define GPIO_OSPEEDR(port) ((port) + 0x08u) /* 2 bits/pin: 10 fast */
#define GPIO_PUPDR(port) ((port) + 0x0Cu)   /* 2 bits/pin: 01 pull-up, 10 pull-down */
#define GPIO_IDR(port) ((port) + 0x10u)
#define GPIO_BSRR(port) ((port) + 0x18u)    /* low half sets, high half resets */
#define GPIO_AFRL(port) ((port) + 0x20u)    /* 4 bits/pin, pins 0..7  */
#define GPIO_AFRH(port) ((port) + 0x24u)    /* 4 bits/pin, pins 8..15 */
#define GPIO_MODE_IN 0u
#define GPIO_MODE_OUT 1u
#define GPIO_MODE_AF 2u

/* ---- USART (RM0090 section 30.6) ---- */
#define USART1_BASE (APB2_BASE + 0x1000u)
#define USART_SR(u) ((u) + 0x00u)
#define USART_SR_TC (1u << 6)
#define USART_SR_TXE (1u << 7)
#define USART_DR(u) ((u) + 0x04u)
#define USART_BRR(u) ((u) + 0x08u) /* OVER8 = 0: BRR = f_pclk / baud, 12.4 format */
#define USART_CR1(u) ((u) + 0x0Cu)
#define USART_CR1_RE (1u << 2)
#define USART_CR1_TE (1u << 3)
#define USART_CR1_UE (1u << 13)
#define USART_CR2(u) ((u) + 0x10u)
#define USART_CR3(u) ((u) + 0x14u)

/* ---- general-purpose timers TIM2..TIM5 (RM0090 section 18.4) ---- */
#define TIM2_BASE (APB1_BASE + 0x0000u) /* 32-bit counter */
#define TIM5_BASE (APB1_BASE + 0x0C00u) /* 32-bit counter */
#define TIM_CR1(t) ((t) + 0x00u)
#define TIM_CR1_CEN (1u << 0)
#define TIM_CR1_URS (1u << 2) /* only overflow raises the update interrupt */
#define TIM_CR1_ARPE (1u << 7)
#define TIM_DIER(t) ((t) + 0x0Cu)
#define TIM_DIER_UIE (1u << 0)
#define TIM_SR(t) ((t) + 0x10u)
#define TIM_SR_UIF (1u << 0) /* rc_w0: write 0 to clear */
#define TIM_EGR(t) ((t) + 0x14u)
#define TIM_EGR_UG (1u << 0)
#define TIM_CNT(t) ((t) + 0x24u)
#define TIM_PSC(t) ((t) + 0x28u)
#define TIM_ARR(t) ((t) + 0x2Cu)

/* ---- SPI (RM0090 section 28.5) ---- */
#define SPI1_BASE (APB2_BASE + 0x3000u)
#define SPI_CR1(s) ((s) + 0x00u)
#define SPI_CR1_CPHA (1u << 0)
#define SPI_CR1_CPOL (1u << 1)
#define SPI_CR1_MSTR (1u << 2)
#define SPI_CR1_BR_SHIFT 3u /* f_pclk / 2^(BR+1) */
#define SPI_CR1_SPE (1u << 6)
#define SPI_CR1_SSI (1u << 8)
#define SPI_CR1_SSM (1u << 9)
#define SPI_SR(s) ((s) + 0x08u)
#define SPI_SR_RXNE (1u << 0)
#define SPI_SR_TXE (1u << 1)
#define SPI_SR_BSY (1u << 7)
#define SPI_DR(s) ((s) + 0x0Cu)

/* ---- SYSCFG and EXTI (RM0090 sections 9.2, 12.3) ---- */
#define SYSCFG_BASE (APB2_BASE + 0x3800u)
#define SYSCFG_EXTICR(n) (SYSCFG_BASE + 0x08u + 4u * (n)) /* 4 bits per line */
#define EXTI_BASE (APB2_BASE + 0x3C00u)
#define EXTI_IMR (EXTI_BASE + 0x00u)
#define EXTI_RTSR (EXTI_BASE + 0x08u)
#define EXTI_FTSR (EXTI_BASE + 0x0Cu)
#define EXTI_SWIER (EXTI_BASE + 0x10u)
#define EXTI_PR (EXTI_BASE + 0x14u) /* rc_w1: write 1 to clear */

/* ---- bxCAN (RM0090 section 32.9) ---- */
#define CAN1_BASE (APB1_BASE + 0x6400u)
#define CAN_MCR (CAN1_BASE + 0x000u)
#define CAN_MCR_INRQ (1u << 0)
#define CAN_MCR_SLEEP (1u << 1)
#define CAN_MCR_TXFP (1u << 2) /* 1: transmit in request order, 0: by identifier */
#define CAN_MCR_RFLM (1u << 3)
#define CAN_MCR_NART (1u << 4)
#define CAN_MCR_AWUM (1u << 5)
#define CAN_MCR_ABOM (1u << 6) /* automatic bus-off recovery */
#define CAN_MCR_TTCM (1u << 7)
#define CAN_MCR_RESET (1u << 15)
#define CAN_MCR_DBF (1u << 16) /* frozen while a debugger halts the core */
#define CAN_MSR (CAN1_BASE + 0x004u)
#define CAN_MSR_INAK (1u << 0)
#define CAN_MSR_SLAK (1u << 1)
#define CAN_MSR_ERRI (1u << 2)
#define CAN_TSR (CAN1_BASE + 0x008u)
#define CAN_TSR_RQCP(n) (1u << (8u * (n)))        /* request completed (rc_w1, with TXOK/ALST/TERR) */
#define CAN_TSR_TXOK(n) (1u << (8u * (n) + 1u))   /* ... and it was sent */
#define CAN_TSR_ABRQ(n) (1u << (8u * (n) + 7u))   /* abort request */
#define CAN_TSR_TME(n) (1u << (26u + (n)))        /* mailbox empty */
#define CAN_TSR_TME_MASK (7u << 26)
#define CAN_RF0R (CAN1_BASE + 0x00Cu)
#define CAN_RF0R_FMP0_MASK 0x3u
#define CAN_RF0R_FULL0 (1u << 3)
#define CAN_RF0R_FOVR0 (1u << 4)
#define CAN_RF0R_RFOM0 (1u << 5)
#define CAN_IER (CAN1_BASE + 0x014u)
#define CAN_IER_TMEIE (1u << 0)
#define CAN_IER_FMPIE0 (1u << 1)
#define CAN_IER_FOVIE0 (1u << 3)
#define CAN_IER_EPVIE (1u << 9)
#define CAN_IER_BOFIE (1u << 10)
#define CAN_IER_ERRIE (1u << 15)
#define CAN_ESR (CAN1_BASE + 0x018u)
#define CAN_ESR_EWGF (1u << 0)
#define CAN_ESR_EPVF (1u << 1)
#define CAN_ESR_BOFF (1u << 2)
#define CAN_ESR_TEC_SHIFT 16u
#define CAN_ESR_REC_SHIFT 24u
#define CAN_BTR (CAN1_BASE + 0x01Cu)
#define CAN_BTR_BRP_SHIFT 0u  /* tq = (BRP + 1) / f_pclk1 */
#define CAN_BTR_TS1_SHIFT 16u /* BS1 = TS1 + 1 tq, 1..16 */
#define CAN_BTR_TS2_SHIFT 20u /* BS2 = TS2 + 1 tq, 1..8  */
#define CAN_BTR_SJW_SHIFT 24u /* SJW = SJW + 1 tq, 1..4  */
#define CAN_BTR_LBKM (1u << 30)
#define CAN_BTR_SILM (1u << 31)
/* transmit mailbox n (0..2) */
#define CAN_TIR(n) (CAN1_BASE + 0x180u + 0x10u * (n))
#define CAN_TIR_TXRQ (1u << 0)
#define CAN_TIR_STID_SHIFT 21u
#define CAN_TDTR(n) (CAN1_BASE + 0x184u + 0x10u * (n))
#define CAN_TDLR(n) (CAN1_BASE + 0x188u + 0x10u * (n))
#define CAN_TDHR(n) (CAN1_BASE + 0x18Cu + 0x10u * (n))
/* receive FIFO 0 output mailbox */
#define CAN_RI0R (CAN1_BASE + 0x1B0u)
#define CAN_RIR_IDE (1u << 2)
#define CAN_RIR_RTR (1u << 1)
#define CAN_RIR_STID_SHIFT 21u
#define CAN_RDT0R (CAN1_BASE + 0x1B4u)
#define CAN_RDL0R (CAN1_BASE + 0x1B8u)
#define CAN_RDH0R (CAN1_BASE + 0x1BCu)
/* filters (banks 0..27 shared with CAN2, which starts at CAN2SB = 14) */
#define CAN_FMR (CAN1_BASE + 0x200u)
#define CAN_FMR_FINIT (1u << 0)
#define CAN_FM1R (CAN1_BASE + 0x204u)  /* 0: mask mode, 1: list mode */
#define CAN_FS1R (CAN1_BASE + 0x20Cu)  /* 0: dual 16-bit, 1: single 32-bit */
#define CAN_FFA1R (CAN1_BASE + 0x214u) /* 0: FIFO 0 */
#define CAN_FA1R (CAN1_BASE + 0x21Cu)  /* 1: bank active */
#define CAN_FR1(bank) (CAN1_BASE + 0x240u + 8u * (bank))
#define CAN_FR2(bank) (CAN1_BASE + 0x244u + 8u * (bank))

/* ---- independent watchdog (RM0090 section 19.4) ---- */
#define IWDG_BASE 0x40003000u
#define IWDG_KR (IWDG_BASE + 0x00u)
#define IWDG_KEY_ACCESS 0x5555u
#define IWDG_KEY_RELOAD 0xAAAAu
#define IWDG_KEY_START 0xCCCCu
#define IWDG_PR (IWDG_BASE + 0x04u)  /* 0..6: LSI / 4 .. / 256 */
#define IWDG_RLR (IWDG_BASE + 0x08u) /* 12-bit reload */
#define IWDG_SR (IWDG_BASE + 0x0Cu)
#define IWDG_SR_PVU (1u << 0)
#define IWDG_SR_RVU (1u << 1)

/* ---- debug MCU (RM0090 section 38.16): freeze the watchdog under a debugger ---- */
#define DBGMCU_APB1_FZ (0xE0042008u)
#define DBGMCU_APB1_FZ_IWDG_STOP (1u << 12)

/* interrupt numbers (RM0090 table 61; the same on STM32F2, RM0033 table 25) */
#define IRQ_EXTI0 6u
#define IRQ_EXTI4 10u
#define IRQ_CAN1_TX 19u
#define IRQ_CAN1_RX0 20u
#define IRQ_CAN1_SCE 22u
#define IRQ_EXTI9_5 23u
#define IRQ_TIM2 28u
#define IRQ_SPI1 35u
#define IRQ_USART1 37u
#define IRQ_EXTI15_10 40u
#define IRQ_TIM5 50u
#define IRQ_COUNT 82u /* STM32F405: 82 peripheral vectors (F205: 81, the last one FPU) */

#endif /* HAAC_STM32F4_REGS_H */
