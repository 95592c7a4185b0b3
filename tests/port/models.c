/*
 * models.c - the models of the MCU as one set: mapped once, reset together
 * with the MCU (bench_reset). The world outside the MCU (the CAN bus and
 * its other nodes, the sensor's power) is reset by the tests.
 */
#include "bench.h"
#include "models.h"

void rcc_model_map(void);
void flash_model_map(void);
void gpio_model_map(void);
void usart_model_map(void);
void tim_model_map(void);
void exti_model_map(void);
void spi_adxl_model_map(void);
void iwdg_model_map(void);
void bxcan_model_map(void);
void rcc_model_reset(bench_reset_t cause);
void flash_model_reset(void);
void gpio_model_reset(void);
void gpio_model_world_reset(void);
void usart_model_reset(void);
void tim_model_reset(void);
void exti_model_reset(void);
void spi_adxl_model_reset(void);
void adxl_power_on(void);
void iwdg_model_reset(void);
void bxcan_model_reset(void);

void models_map(void)
{
    rcc_model_map();
    flash_model_map();
    gpio_model_map();
    usart_model_map();
    tim_model_map();
    exti_model_map();
    spi_adxl_model_map();
    iwdg_model_map();
    bxcan_model_map();
    gpio_model_world_reset();
    adxl_power_on(); /* registers its chip-select watch */
}

void models_mcu_reset(bench_reset_t cause)
{
    rcc_model_reset(cause);
    flash_model_reset();
    if (cause == BENCH_RESET_POWER_ON) {
        gpio_model_world_reset();
        adxl_power_on();
    }
    gpio_model_reset();
    usart_model_reset();
    tim_model_reset();
    exti_model_reset();
    spi_adxl_model_reset();
    iwdg_model_reset();
    bxcan_model_reset();
}
