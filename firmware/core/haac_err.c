#include "haac_err.h"

const char *haac_err_name(haac_err_t err)
{
    switch (err) {
    case HAAC_OK: return "OK";
    case HAAC_EINVAL: return "EINVAL";
    case HAAC_ENONFINITE: return "ENONFINITE";
    case HAAC_ERANGE: return "ERANGE";
    case HAAC_ESTATE: return "ESTATE";
    case HAAC_ETIMEOUT: return "ETIMEOUT";
    case HAAC_EIO: return "EIO";
    case HAAC_EAGAIN: return "EAGAIN";
    case HAAC_EOVERFLOW: return "EOVERFLOW";
    case HAAC_EPROTO: return "EPROTO";
    case HAAC_EUNSUPPORTED: return "EUNSUPPORTED";
    }
    return "E?";
}
