"""Pure-Python implementation of the hydrofrac coupling protocol (HFCP), see PROTOCOL.md."""
from .messages import (MAJOR, MINOR, HELLO, CONFIG, STATIC, STEP, RESULT, OUTPUT, CHECKPOINT,
                       FINISH, ERROR, FLAG_REPLY, Message, ProtocolError, VersionError, decode,
                       encode, require_finite, type_name)
from .endpoint import SolverEndpoint, TimeoutError_
from .participant import CaseText, Participant, UsageError, run_participant

__all__ = ["MAJOR", "MINOR", "HELLO", "CONFIG", "STATIC", "STEP", "RESULT", "OUTPUT",
           "CHECKPOINT", "FINISH", "ERROR", "FLAG_REPLY", "Message", "ProtocolError",
           "VersionError", "TimeoutError_", "SolverEndpoint", "decode", "encode", "require_finite",
           "type_name",
           "CaseText", "Participant", "UsageError", "run_participant"]
