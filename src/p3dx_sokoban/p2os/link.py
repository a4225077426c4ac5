"""The client end of a P2OS serial link: open, synchronise, send, read, close.

Works on any pyserial port object (a device such as /dev/ttyUSB0, a pty, or a URL such as
socket://127.0.0.1:8101 through serial.serial_for_url). Every read has a timeout: a robot
that stops answering raises LinkError instead of hanging the driver. A packet that is well
framed but breaks the protocol (a SYNC2 reply without its strings, a SIP shorter than its
sonar count says) is dropped and counted at every phase, never raised.
"""
import time

from . import codec
from .params import lookup


class LinkError(Exception):
    """The robot did not answer, answered nonsense, or the port failed."""


class Link:
    def __init__(self, port, log=None, clock=time.monotonic, warn=None):
        self.port = port
        self.deframer = codec.Deframer()
        self.log = log or (lambda message: None)
        self.warn = warn or self.log
        self.malformed = 0        # well-framed packets dropped for breaking the protocol
        self.clock = clock
        self.identity = None      # (name, class, subclass) after sync
        self.params = None

    def send(self, packet):
        try:
            self.port.write(packet)
        except Exception as e:  # pyserial raises SerialException or OSError
            raise LinkError("write failed: %s" % e) from e

    def read_packets(self):
        """Whatever complete packets arrive within the port's read timeout."""
        try:
            waiting = self.port.in_waiting
            data = self.port.read(max(1, waiting))
        except Exception as e:
            raise LinkError("read failed: %s" % e) from e
        return self.deframer.feed(data) if data else []

    def drop(self, what, error):
        self.malformed += 1
        self.warn("%s dropped (%d malformed packets on this link so far): %s"
                  % (what, self.malformed, error))

    def decode_sips(self, packets):
        """The standard SIPs among packets, decoded; a malformed one is dropped and counted."""
        sips = []
        for packet in packets:
            if packet.type in codec.SIP_TYPES:
                try:
                    sips.append(codec.decode_sip(packet))
                except codec.ProtocolError as e:
                    self.drop("malformed SIP", e)
        return sips

    def request_config(self, timeout=1.0):
        """CONFIG 1, then the robot's CONFIGpac decoded (codec.RobotConfig), or None when
        none came within timeout (as ARIA, which then keeps its parameter files' limits).
        The SIPs that arrive meanwhile are not used (this is part of the set-up), but a
        malformed one is counted as always."""
        self.send(codec.command(codec.CONFIG, 1))
        deadline = self.clock() + timeout
        while self.clock() < deadline:
            packets = self.read_packets()
            self.decode_sips(packets)
            for packet in packets:
                if packet.type == codec.CONFIG_PAC:
                    try:
                        return codec.decode_config(packet)
                    except codec.ProtocolError as e:
                        self.drop("CONFIG packet", e)
                        return None
        return None

    def _await(self, wanted_type, timeout):
        """The first packet of wanted_type within timeout, or None. Raises LinkError('open')
        if SIPs arrive, i.e. the robot is still open from an earlier client."""
        deadline = self.clock() + timeout
        while self.clock() < deadline:
            for packet in self.read_packets():
                if packet.type == wanted_type:
                    return packet
                if packet.type in codec.SIP_TYPES:
                    raise LinkError("open")
        return None

    def synchronise(self, attempts=5, timeout=0.5):
        """SYNC0, SYNC1, SYNC2 (each echoed by the robot), then OPEN and PULSE.
        Returns (name, class, subclass)."""
        problem = "no answer"
        for attempt in range(attempts):
            try:
                for step in (codec.SYNC0, codec.SYNC1, codec.SYNC2):
                    self.send(codec.command(step))
                    reply = self._await(step, timeout)
                    if reply is None:
                        raise LinkError("no answer to SYNC%d" % step)
                self.identity = codec.decode_sync2_reply(reply)
                break
            except codec.ProtocolError as e:
                # a garbled identification: drop it and synchronise again from SYNC0
                self.drop("SYNC2 reply", e)
                problem = "bad SYNC2 reply: %s" % e
            except LinkError as e:
                problem = str(e)
                if str(e) == "open":
                    # a previous client left the robot open: close it and start again
                    self.log("robot is still open from an earlier connection: sending CLOSE")
                    self.send(codec.command(codec.CLOSE))
                    time.sleep(0.4)
                    self.port.reset_input_buffer()
                    self.deframer = codec.Deframer()
        else:
            raise LinkError("no synchronisation after %d attempts (last: %s)"
                            % (attempts, problem))
        name, robot_class, subclass = self.identity
        self.params = lookup(robot_class, subclass)
        if self.params is None:
            raise LinkError("unknown robot '%s' of class '%s', subclass '%s': this driver knows "
                            "Pioneer p3dx and p3dx-sh" % self.identity)
        self.send(codec.command(codec.OPEN))
        self.send(codec.command(codec.PULSE))
        return self.identity

    def close(self):
        """STOP and CLOSE, so the robot is left still and ready for the next client."""
        try:
            self.send(codec.command(codec.STOP))
            self.send(codec.command(codec.CLOSE))
            self.port.flush()
        except Exception:
            pass
        finally:
            try:
                self.port.close()
            except Exception:
                pass
