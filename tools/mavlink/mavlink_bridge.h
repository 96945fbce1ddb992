/*
 * mavlink_bridge.h - the MAVLink C library as flock-mavlink uses it: generated at build time by
 * mavgen from the pinned pymavlink's ardupilotmega.xml (tools/mavlink/CMakeLists.txt; nothing
 * generated is committed). Every parser and sender keeps its own mavlink_status_t, so the
 * library's per-channel globals are not used.
 */
#ifndef FLOCK_MAVLINK_BRIDGE_H
#define FLOCK_MAVLINK_BRIDGE_H
#if defined(__GNUC__)
#pragma GCC system_header
#endif
#define MAVLINK_NO_SIGN_PACKET 1
#include "ardupilotmega/mavlink.h"
#endif
