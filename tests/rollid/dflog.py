"""Writes ArduPilot DataFlash (.bin) logs in the real binary format: records 0xA3 0x95 TYPE
payload; an FMT record (type 128) describes each message type before its first use, as
ArduPilot does. ATT is ArduPlane's layout (QccccCCCCB; c and C are centi-degrees)."""
import struct

HEAD = b"\xa3\x95"
FMT_TYPE = 128
ATT_TYPE = 35
ATT_FORMAT = "QccccCCCCB"
ATT_COLUMNS = "TimeUS,DesRoll,Roll,DesPitch,Pitch,DesYaw,Yaw,ErrRP,ErrYaw,AEKF"


def fmt_record(msg_type, length, name, fmt, columns):
    body = struct.pack("<BB4s16s64s", msg_type, length, name.encode(), fmt.encode(), columns.encode())
    return HEAD + bytes([FMT_TYPE]) + body


def att_record(time_us, des_roll_deg, roll_deg, pitch_deg=0.0, yaw_deg=0.0):
    body = struct.pack("<QhhhhHHHHB", int(time_us), int(round(des_roll_deg * 100)), int(round(roll_deg * 100)),
                       0, int(round(pitch_deg * 100)), 0, int(round((yaw_deg % 360) * 100)), 0, 0, 0)
    return HEAD + bytes([ATT_TYPE]) + body


def write_log(path, t_s, des_roll_deg, roll_deg):
    att_len = 3 + struct.calcsize("<QhhhhHHHHB")
    out = [fmt_record(FMT_TYPE, 89, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns"),
           fmt_record(ATT_TYPE, att_len, "ATT", ATT_FORMAT, ATT_COLUMNS)]
    for t, d, r in zip(t_s, des_roll_deg, roll_deg):
        out.append(att_record(round(t * 1e6), d, r))
    data = b"".join(out)
    with open(path, "wb") as f:
        f.write(data)
    return data
