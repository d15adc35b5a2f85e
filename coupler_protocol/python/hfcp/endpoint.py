"""The solver end of HFCP: a DEALER whose routing id is the role (PROTOCOL.md section 1)."""
import zmq

from .messages import decode, encode


class TimeoutError_(RuntimeError):
    """A wait that passed its deadline."""


class SolverEndpoint:
    """Connects to the orchestrator at `endpoint` as `role` ('dem' or 'lbm')."""

    def __init__(self, endpoint, role):
        self.role = role
        self._ctx = zmq.Context()
        self._sock = self._ctx.socket(zmq.DEALER)
        self._sock.setsockopt(zmq.LINGER, 1000)
        self._sock.setsockopt(zmq.ROUTING_ID, role.encode("ascii"))
        try:
            self._sock.connect(endpoint)
        except zmq.ZMQError as e:
            self.close()
            raise ValueError("cannot connect to coupling endpoint %r: %s" % (endpoint, e)) from None

    def send(self, msg, timeout_ms=5000):
        self._sock.setsockopt(zmq.SNDTIMEO, timeout_ms)
        try:
            self._sock.send_multipart(encode(msg), copy=False)
        except zmq.Again:
            raise TimeoutError_("solver %r: sending %s: no progress within %d ms" % (
                self.role, msg.label, timeout_ms)) from None

    def receive(self, timeout_ms):
        """The next message from the orchestrator; TimeoutError_ past the deadline."""
        if not self._sock.poll(timeout_ms, zmq.POLLIN):
            raise TimeoutError_("solver %r: no message from the orchestrator within %d ms" % (
                self.role, timeout_ms))
        return decode(self._sock.recv_multipart(copy=False), "the orchestrator")

    def close(self):
        self._sock.close()
        self._ctx.term()
