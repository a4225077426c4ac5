"""A guard for rospy's TCPROS server: one stray connection must not cut a node off.

rospy (1.15, Debian's python3-rospy) takes a node's inbound TCPROS connections one at a time,
in one thread, and reads each one's handshake header with no timeout (ros/ros_comm#1918).
So a single client that connects and never sends a whole header holds off every later
subscriber of every topic of the node, for as long as it stays connected: a port scan, or an
XML-RPC request meant for a node that died, whose port this node's server now has (rosmaster
calls `shutdown` and `publisherUpdate` on the URIs of nodes that died without unregistering,
with no timeout, so both sides wait for ever). The node goes on running and publishing, and
nobody new hears it.

init_node() (rospy.init_node behind the guard; every node of the package starts with it)
hands each inbound connection to a thread of its own, which waits at most
HANDSHAKE_TIMEOUT for a whole header before rospy reads it; a connection that sends none, or
something that is not TCPROS, is closed with a warning naming the peer.
"""
import socket
import struct
import threading
import time

HANDSHAKE_TIMEOUT = 5.0        # s for a client to send its whole header (rospy: for ever)
MAX_HEADER = 1 << 20           # bytes: a real header is under a few kB, "POST" reads as 1.4 GB
_PEEK_PERIOD = 0.01            # s between looks at a header that came in pieces

_guarded = False


def header_problem(data):
    """What is wrong with the first bytes of an inbound connection, None if they hold a whole
    TCPROS header (a 4-byte little-endian length and that many bytes), '' if more must come."""
    if len(data) < 4:
        return ""
    size = struct.unpack("<I", data[:4])[0]
    if size > MAX_HEADER:
        return "it is not TCPROS (a header of %d bytes; it starts %r)" % (size, data[:16])
    return None if len(data) >= 4 + size else ""


def _await_header(sock):
    """None once a whole header waits in the socket (not read: rospy reads it), else what
    went wrong."""
    deadline = time.monotonic() + HANDSHAKE_TIMEOUT
    wanted = 4
    try:
        while True:
            sock.settimeout(max(deadline - time.monotonic(), 1e-3))
            data = sock.recv(wanted, socket.MSG_PEEK)
            if not data:
                return "it closed before sending a header"
            problem = header_problem(data)
            if problem != "":
                return problem
            if len(data) >= 4:
                wanted = 4 + struct.unpack("<I", data[:4])[0]
            if time.monotonic() > deadline:
                raise socket.timeout()
            # a header that came in pieces: the next piece is a few ms away, if it comes
            time.sleep(_PEEK_PERIOD)
    except socket.timeout:
        return "it sent no whole header within %g s" % HANDSHAKE_TIMEOUT
    except OSError as e:
        return "reading its header failed: %s" % e
    finally:
        try:
            sock.settimeout(None)      # rospy's transports expect a blocking socket
        except OSError:
            pass


def init_node(name, **kwargs):
    """rospy.init_node, with this process's TCPROS server guarded."""
    import rospy
    guard()
    rospy.init_node(name, **kwargs)


def guard():
    """Install the guard; before rospy.init_node (the server takes its callback when it
    starts). Idempotent."""
    global _guarded
    if _guarded:
        return
    import rospy
    from rospy.impl.tcpros_base import TCPROSServer
    serve_one = TCPROSServer._tcp_server_callback

    def handshake(server, sock, client_addr):
        problem = _await_header(sock)
        if problem:
            rospy.logwarn("inbound TCPROS connection from %s:%d closed: %s"
                          % (client_addr[0], client_addr[1], problem))
            sock.close()
            return
        serve_one(server, sock, client_addr)

    def accept(server, sock, client_addr):
        threading.Thread(target=handshake, args=(server, sock, client_addr), daemon=True,
                         name="tcpros-handshake-%s:%d" % client_addr[:2]).start()

    TCPROSServer._tcp_server_callback = accept
    _guarded = True
