"""Writers of the autopilots' log files for the tests: a DataFlash log (ArduPilot's record layout: a 3-byte header,
FMT records describing each message, FMTU/UNIT/MULT its units) and a ULog file (PX4's: a 16-byte header, format and
subscription messages, data messages), both with ``struct``, so that a test can turn a known flight into either and
read it back with pymavlink and pyulog.

Each writer takes the signals of one flight on one time line, as float32 where the autopilots store float32: the
test writes the CSV form from the same rounded values, so that all forms carry the same numbers.
"""
import struct

import numpy as np

HEAD = bytes([0xA3, 0x95])
FMT_TYPE = 0x80
# DataFlash format characters and their struct codes (pymavlink DFReader.FORMAT_TO_STRUCT; no multipliers here)
CODES = {"B": "B", "b": "b", "H": "H", "h": "h", "I": "I", "i": "i", "Q": "Q", "q": "q", "f": "f", "d": "d",
         "n": "4s", "N": "16s", "Z": "64s"}


class DataFlash:
    """Records written in order to a DataFlash byte string."""

    def __init__(self):
        self.out = bytearray()
        self.types = {}
        self.define("FMT", "BBnNZ", "Type,Length,Name,Format,Columns", FMT_TYPE)

    def define(self, name, fmt, columns, type_=None):
        type_ = type_ if type_ is not None else 0x81 + len(self.types) - 1
        body = struct.Struct("<" + "".join(CODES[c] for c in fmt))
        self.types[name] = (type_, body)
        length = 3 + body.size
        self.out += HEAD + bytes([FMT_TYPE]) + self.types["FMT"][1].pack(
            type_, length, name.encode(), fmt.encode(), columns.encode())

    def write(self, name, *values):
        type_, body = self.types[name]
        self.out += HEAD + bytes([type_]) + body.pack(*(v.encode() if isinstance(v, str) else v for v in values))


UNITS = {"s": "s", "v": "V", "A": "A", "d": "deg", "m": "m", "n": "m/s", "P": "Pa", "q": "rpm", "-": ""}
MULTS = {"F": 1e-6, "0": 1.0, "-": 0.0}


def write_dataflash(path, time_us, voltage, current, pitch_deg, north, down, altitude, pressure, airborne,
                    rpm=None, units=True, battery_instances=(0,), current_unit="A"):
    """A DataFlash log of one flight: BAT (each instance of ``battery_instances`` the same), ATT (roll 0, the pitch),
    XKF1 (core 0: VN, VE 0, VD), CTUN Alt, BARO Press, EV NOT_LANDED / LAND_COMPLETE at each change of
    ``airborne``, and ESC (four motors at ``rpm``) where given. ``units``: with FMTU/UNIT/MULT records (the
    current's unit record ``current_unit``: "mA" writes the current in mA, any other label the amperes under it)."""
    log = DataFlash()
    messages = [("BAT", "QBff", "TimeUS,Inst,Volt,Curr", "s#vA", "F-00"),
                ("ATT", "Qff", "TimeUS,Roll,Pitch", "sdd", "F00"),
                ("XKF1", "QBfff", "TimeUS,C,VN,VE,VD", "s#nnn", "F-000"),
                ("CTUN", "Qf", "TimeUS,Alt", "sm", "F0"),
                ("BARO", "QBf", "TimeUS,I,Press", "s#P", "F-0"),
                ("EV", "QB", "TimeUS,Id", "s-", "F-"),
                ("ESC", "QBf", "TimeUS,Instance,RPM", "s#q", "F-0")]
    if units:
        log.define("UNIT", "QbZ", "TimeUS,Id,Label")
        log.define("MULT", "Qbd", "TimeUS,Id,Mult")
        log.define("FMTU", "QBNN", "TimeUS,FmtType,UnitIds,MultIds")
    for name, fmt, columns, _, _ in messages:
        log.define(name, fmt, columns)
    if units:
        labels = {**UNITS, "A": current_unit}
        for k, (uid, label) in enumerate(labels.items()):
            log.write("UNIT", 0, ord(uid), label)
        for mid, mult in MULTS.items():
            log.write("MULT", 0, ord(mid), mult)
        for name, _, _, unit_ids, mult_ids in messages:
            log.write("FMTU", 0, log.types[name][0], unit_ids, mult_ids)
    state = None
    for k, t in enumerate(time_us):
        t = int(t)
        if bool(airborne[k]) != state:
            state = bool(airborne[k])
            log.write("EV", t, 28 if state else 18)
        for instance in battery_instances:
            log.write("BAT", t, instance, voltage[k], current[k] * (1000.0 if current_unit == "mA" else 1.0))
        log.write("ATT", t, 0.0, pitch_deg[k])
        log.write("XKF1", t, 0, north[k], 0.0, down[k])
        log.write("CTUN", t, altitude[k])
        log.write("BARO", t, 0, pressure[k])
        if rpm is not None:
            for motor in range(4):
                log.write("ESC", t, motor, rpm[k])
    path.write_bytes(bytes(log.out))
    return path


ULOG_MAGIC = b"ULog\x01\x12\x35"
ULOG_TYPES = {"uint64_t": "Q", "float": "f", "uint8_t": "B", "int8_t": "b", "bool": "?", "int32_t": "i"}


class ULog:
    """A ULog file's messages written in order."""

    def __init__(self, start_us=0):
        self.out = bytearray(ULOG_MAGIC + bytes([1]) + struct.pack("<Q", start_us))
        self.formats, self.subscriptions = {}, {}
        # the flag bits message ULog version 1 files begin with: no incompatible flags, no appended data
        self._message(b"B", bytes(8) + bytes(8) + struct.pack("<3Q", 0, 0, 0))

    def _message(self, kind, payload):
        self.out += struct.pack("<HB", len(payload), ord(kind)) + payload

    def format(self, name, fields):
        """``fields``: (type, name) pairs, the first ("uint64_t", "timestamp")."""
        self.formats[name] = fields
        self._message(b"F", f"{name}:{''.join(f'{t} {n};' for t, n in fields)}".encode())

    def subscribe(self, name, multi_id=0):
        msg_id = len(self.subscriptions)
        self.subscriptions[(name, multi_id)] = msg_id
        self._message(b"A", struct.pack("<BH", multi_id, msg_id) + name.encode())

    def data(self, name, values, multi_id=0):
        fields = self.formats[name]
        packed = struct.pack("<" + "".join(ULOG_TYPES[t] for t, _ in fields), *values)
        self._message(b"D", struct.pack("<H", self.subscriptions[(name, multi_id)]) + packed)


def write_ulog(path, time_us, voltage, current, quaternion, vx, vz, z, pressure, airborne, airspeed=None, rpm=None):
    """A ULog file of one flight: battery_status, vehicle_attitude (``quaternion``: w, x, y, z rows),
    vehicle_local_position (x, y 0; ``z``, ``vx``, vy 0, ``vz``), vehicle_air_data, vehicle_land_detected,
    airspeed_validated and esc_status (four ESCs at ``rpm``) where given."""
    log = ULog()
    log.format("battery_status", [("uint64_t", "timestamp"), ("float", "voltage_v"), ("float", "current_a"),
                                  ("uint8_t", "connected")])
    log.format("vehicle_attitude", [("uint64_t", "timestamp")] + [("float", f"q[{k}]") for k in range(4)])
    log.format("vehicle_local_position", [("uint64_t", "timestamp")] + [("float", f) for f in
                                                                         ("x", "y", "z", "vx", "vy", "vz")])
    log.format("vehicle_air_data", [("uint64_t", "timestamp"), ("float", "baro_pressure_pa")])
    log.format("vehicle_land_detected", [("uint64_t", "timestamp"), ("bool", "landed")])
    log.format("airspeed_validated", [("uint64_t", "timestamp"), ("float", "true_airspeed_m_s")])
    log.format("esc_status", [("uint64_t", "timestamp"), ("uint8_t", "esc_count")] +
               [("int32_t", f"esc[{k}].esc_rpm") for k in range(4)])
    topics = ["battery_status", "vehicle_attitude", "vehicle_local_position", "vehicle_air_data",
              "vehicle_land_detected"] + (["airspeed_validated"] if airspeed is not None else []) + \
        (["esc_status"] if rpm is not None else [])
    for name in topics:
        log.subscribe(name)
    for k, t in enumerate(time_us):
        t = int(t)
        log.data("battery_status", (t, voltage[k], current[k], 1))
        log.data("vehicle_attitude", (t, *quaternion[k]))
        log.data("vehicle_local_position", (t, 0.0, 0.0, z[k], vx[k], 0.0, vz[k]))
        log.data("vehicle_air_data", (t, pressure[k]))
        log.data("vehicle_land_detected", (t, not airborne[k]))
        if airspeed is not None:
            log.data("airspeed_validated", (t, airspeed[k]))
        if rpm is not None:
            log.data("esc_status", (t, 4, *([int(rpm[k])] * 4)))
    path.write_bytes(bytes(log.out))
    return path


def float32(x):
    """Values as the autopilots store them."""
    return np.asarray(x, dtype=np.float32).astype(np.float64)
