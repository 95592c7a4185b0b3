/*
 * sil.h - the drive as a library for the host simulator (software in the
 * loop). The same application code as the Linux and MCU ports, with HAL
 * instances that keep the bus in memory: the simulator hands every frame it
 * puts on the "bus" to sil_rx(), advances time with sil_tick() and collects
 * the drive's frames with sil_tx_pop(). Nothing is global: several drives can
 * live in one process (the float and the fixed-point one side by side).
 *
 * Plain C types only, for ctypes (host/haac/drive/sil.py).
 */
#ifndef HAAC_SIL_H
#define HAAC_SIL_H

#include <stddef.h>
#include <stdint.h>

typedef struct sil sil_t;

/* Bytes to allocate for one sil_t (caller-owned, 8-byte aligned). */
size_t sil_size(void);

/*
 * Boot a drive into s. numeric "f32" or "q16"; kind, preset, model as in
 * ctrl_params.h; sync 0 = tick (realtime), 1 = sensor (lockstep).
 * Returns 0 (haac_err_t) or a negative error; the drive then sits in FAULT.
 * Everything in s is new except the post-mortem record (docs/trace.md): a
 * second sil_init on the same s is a reboot that finds it.
 */
int sil_init(sil_t *s, const char *numeric, int kind, int preset, int model, int sync,
             uint32_t period_us, uint32_t comm_timeout_periods);

/*
 * Boot a drive on a protocol (0 DBC, 1 CANopen, 2 the stored one) at
 * node_id (0: the stored one), its parameters in the file store (NULL: no
 * store), as the Linux drive's --protocol, --node-id and --store: paper
 * preset of HAAC on the arm, sensor sync, the given period and timeout.
 * The store stays open until sil_close. Returns 0 or a negative error (the
 * drive then sits in FAULT, answering on the bus).
 */
int sil_init_node(sil_t *s, const char *numeric, int protocol, int node_id, const char *store,
                  uint32_t period_us, uint32_t comm_timeout_periods);

/* The serial number (0x1018 sub 4, the LSS address's last part) of the
 * drive, in force from a power cycle that it does at once. Returns as sil_init. */
int sil_set_serial(sil_t *s, uint32_t serial);

/* Power off and on: drive_init again with the configuration and the store of
 * the last init (whatever was stored since is loaded). Returns as sil_init. */
int sil_power_cycle(sil_t *s);

/* Close the store (sil_init_node); the drive must not be used after. */
void sil_close(sil_t *s);

/* A frame on the bus. AccelIn frames feed the virtual accelerometer (its
 * data-ready event); every other frame goes to the application. */
int sil_rx(sil_t *s, uint32_t id, uint32_t dlc, const uint8_t *data);

/* One control period of simulated time. */
void sil_tick(sil_t *s);

/* Oldest frame the drive sent: 1 and the frame, or 0 when none is left. */
int sil_tx_pop(sil_t *s, uint32_t *id, uint32_t *dlc, uint8_t *data);

/*
 * The batched form of the three calls above, for speed: optionally one tick,
 * then n_in frames in, then up to max_out frames out. Frames are 16-byte
 * records: id (uint32, little-endian), dlc (uint32), data[8]. Returns the
 * number of records written to out (the rest stays queued).
 */
int sil_exchange(sil_t *s, int tick, const uint8_t *in, int n_in, uint8_t *out, int max_out);

/* Drive state (drive_state_t) and counters (drive_stats_t by index). */
int sil_state(const sil_t *s);
int sil_stat_count(void);
const char *sil_stat_name(int index);
uint32_t sil_stat(const sil_t *s, int index);
uint32_t sil_accel_overruns(const sil_t *s);

/*
 * The firmware's model (model_eval.h) in backend numeric ("f32" or "q16"):
 * Phi(q, qdot, v, a), n x m row-major; D, C (n x n), G (n) for parameters p.
 * Returns 0 or a negative error (unknown backend or model).
 */
int sil_model_regressor(const char *numeric, int model, const float *q, const float *qdot, const float *v,
                        const float *a, float *phi);
int sil_model_dcg(const char *numeric, int model, const float *p, const float *q, const float *qdot, float *d,
                  float *c, float *g);

#endif /* HAAC_SIL_H */
