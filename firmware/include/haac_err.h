/*
 * haac_err.h - the one error type of the firmware.
 *
 * 0 is success, every failure is a distinct negative value. Functions
 * document which of these they return. Runtime faults (bad input, a frame
 * that does not validate, a timeout) return an error; programmer bugs
 * (a NULL where the contract forbids it) are also reported as
 * HAAC_EINVAL so that the drive can fall back to a safe output instead
 * of halting.
 */
#ifndef HAAC_ERR_H
#define HAAC_ERR_H

typedef enum {
    HAAC_OK = 0,
    HAAC_EINVAL = -1,   /* argument or configuration out of its contract   */
    HAAC_ENONFINITE = -2, /* NaN or infinity in an input or a result       */
    HAAC_ERANGE = -3,   /* a finite value outside its allowed range         */
    HAAC_ESTATE = -4,   /* operation not allowed in the current state       */
    HAAC_ETIMEOUT = -5, /* a hardware wait or a watchdog expired            */
    HAAC_EIO = -6,      /* the HAL reported a transfer failure              */
    HAAC_EAGAIN = -7,   /* nothing to do now (empty queue, no frame)        */
    HAAC_EOVERFLOW = -8, /* a queue or buffer was full; data was dropped    */
    HAAC_EPROTO = -9,   /* a frame failed validation (id, DLC, sequence)    */
    HAAC_EUNSUPPORTED = -10 /* feature not available on this build/port     */
} haac_err_t;

/* Short, static, human-readable name of an error ("EINVAL", ...). */
const char *haac_err_name(haac_err_t err);

#endif /* HAAC_ERR_H */
