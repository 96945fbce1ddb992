/* status.c - text for status codes (see flock/flock.h). */
#include "flock/flock.h"

const char *flock_strerror(int status)
{
#ifdef FLOCK_NO_ERRSTR
    (void)status;
    return "";
#else
    switch (status) {
    case FLOCK_OK: return "ok";
    case FLOCK_CLAMPED: return "state outside the grid, clamped to its edge";
    case FLOCK_EINVAL: return "invalid argument";
    case FLOCK_ENONFINITE: return "input is NaN or infinite";
    case FLOCK_ERANGE: return "input value out of range";
    case FLOCK_EGRID: return "invalid grid description";
    case FLOCK_EPARAM: return "invalid parameters";
    case FLOCK_ETRUNC: return "table truncated";
    case FLOCK_EMAGIC: return "not a flock table (bad magic)";
    case FLOCK_EVERSION: return "unsupported table format version";
    case FLOCK_EHEADER: return "table header field out of range";
    case FLOCK_ECRC: return "table checksum mismatch";
    case FLOCK_EOFFSET: return "table index offset out of bounds";
    case FLOCK_EPAYLOAD: return "table payload does not decode";
    default: return "unknown status";
    }
#endif
}
