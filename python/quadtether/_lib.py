"""ctypes bindings of libquadtether (src/api/qtapi.h): the library beside this file, or the
one QUADTETHER_LIB names."""

import ctypes as C
import os

_here = os.path.dirname(os.path.abspath(__file__))
_path = os.environ.get("QUADTETHER_LIB") or os.path.join(_here, "libquadtether.so")
lib = C.CDLL(_path)

API_VERSION = 1

# what a step ended with, and the readers' fields (the enums of qtapi.h)
STEP_OK, STEP_TERMINATED, STEP_TRUNCATED, STEP_ERROR = 0, 1, 2, -1
(FIELD_OBS, FIELD_SIGNALS, FIELD_STATE, FIELD_REF, FIELD_TIME, FIELD_TENSION, FIELD_COSTS,
 FIELD_MARGINS, FIELD_MARGINS_NOW, FIELD_ACTION, FIELD_COMMAND, FIELD_INPUT, FIELD_SCN_STEP,
 FIELD_EXPERT, FIELD_REWARD_W, FIELD_EVENT_COUNT, FIELD_PACKED) = range(17)
# the fields of FIELD_PACKED, in order
PACKED = ["obs", "state", "ref", "t", "Q", "scenario_step", "event_count", "costs",
          "constraint_values", "command", "expert"]
_PACKED_FIELDS = [FIELD_OBS, FIELD_STATE, FIELD_REF, FIELD_TIME, FIELD_TENSION, FIELD_SCN_STEP,
                  FIELD_EVENT_COUNT, FIELD_COSTS, FIELD_MARGINS, FIELD_COMMAND, FIELD_EXPERT]

_dp = C.c_void_p  # a numpy array's .ctypes.data
_ip = C.c_void_p
_sz = C.c_size_t
_strs = C.POINTER(C.c_char_p)


def _proto(name, res, *args):
    f = getattr(lib, name)
    f.restype = res
    f.argtypes = list(args)
    return f


qt_env_new = _proto("qt_env_new", C.c_void_p, C.c_char_p, C.c_char_p, _strs, C.c_int,
                    C.c_char_p, _sz)
qt_env_free = _proto("qt_env_free", None, C.c_void_p)
qt_env_configure = _proto("qt_env_configure", C.c_int, C.c_void_p, _strs, C.c_int, C.c_char_p,
                          _sz)
qt_env_reset = _proto("qt_env_reset", None, C.c_void_p, C.c_uint64)
qt_env_step = _proto("qt_env_step", C.c_int, C.c_void_p, _dp, C.c_char_p, _sz)
qt_env_get = _proto("qt_env_get", None, C.c_void_p, C.c_int, _dp)
qt_field_width = _proto("qt_field_width", C.c_int, C.c_void_p, C.c_int)
qt_env_nobs = _proto("qt_env_nobs", C.c_int, C.c_void_p)
qt_env_nact = _proto("qt_env_nact", C.c_int, C.c_void_p)
qt_env_period_steps = _proto("qt_env_period_steps", C.c_long, C.c_void_p)
qt_env_dt = _proto("qt_env_dt", C.c_double, C.c_void_p)
qt_env_duration = _proto("qt_env_duration", C.c_double, C.c_void_p)
qt_env_obs_name = _proto("qt_env_obs_name", C.c_char_p, C.c_void_p, C.c_int)
qt_env_act_name = _proto("qt_env_act_name", C.c_char_p, C.c_void_p, C.c_int)
qt_env_act_offset = _proto("qt_env_act_offset", C.c_double, C.c_void_p, C.c_int)
qt_env_act_scale = _proto("qt_env_act_scale", C.c_double, C.c_void_p, C.c_int)
qt_env_reason = _proto("qt_env_reason", C.c_char_p, C.c_void_p)
qt_env_status = _proto("qt_env_status", C.c_char_p, C.c_void_p)
qt_env_seed = _proto("qt_env_seed", C.c_uint64, C.c_void_p)
qt_env_expert = _proto("qt_env_expert", None, C.c_void_p, C.c_int)
qt_vary_draw = _proto("qt_vary_draw", C.c_int, _strs, C.c_int, C.c_uint64, _dp, C.c_char_p, _sz)
qt_rule_count = _proto("qt_rule_count", C.c_int)
qt_rule_name = _proto("qt_rule_name", C.c_char_p, C.c_int)
qt_event_name = _proto("qt_event_name", C.c_char_p, C.c_int)
qt_env_events = _proto("qt_env_events", C.c_int, C.c_void_p, C.c_ulong, _dp, C.c_int,
                       C.c_void_p)
qt_source_dir = _proto("qt_source_dir", C.c_char_p)
qt_batch_new = _proto("qt_batch_new", C.c_void_p, C.c_char_p, C.c_char_p, _strs, C.c_int,
                      C.c_int, C.c_int, C.c_char_p, _sz)
qt_batch_free = _proto("qt_batch_free", None, C.c_void_p)
qt_batch_env = _proto("qt_batch_env", C.c_void_p, C.c_void_p, C.c_int)
qt_batch_reset = _proto("qt_batch_reset", None, C.c_void_p, C.c_void_p, C.c_void_p)
qt_batch_step = _proto("qt_batch_step", C.c_int, C.c_void_p, _dp, _ip, C.c_char_p, _sz)
qt_batch_get = _proto("qt_batch_get", None, C.c_void_p, C.c_int, _dp)

RULES = [qt_rule_name(k).decode() for k in range(qt_rule_count())]


def strings(items):
    """A C array of the UTF-8 strings items (kept alive by the returned tuple)."""
    enc = [s.encode() for s in items]
    arr = (C.c_char_p * max(1, len(enc)))(*enc)
    return arr, enc


def vary_draw(items, seed):
    """The values seed draws for the "KEY=DIST" items (qt_vary_draw), or ValueError with the
    message of the item at fault."""
    arr, keep = strings(items)
    out = (C.c_double * max(1, len(items)))()
    err = errbuf()
    if qt_vary_draw(arr, len(items), int(seed), C.addressof(out), err, len(err)) != 0:
        raise ValueError(err.value.decode())
    return list(out[:len(items)])


def errbuf():
    return C.create_string_buffer(2048)


def dptr(a):
    return a.ctypes.data


def packed_slices(h):
    """{name: slice} of FIELD_PACKED for handle h, and its width."""
    out, at = {}, 0
    for name, f in zip(PACKED, _PACKED_FIELDS):
        w = qt_field_width(h, f)
        out[name] = slice(at, at + w)
        at += w
    return out, at
