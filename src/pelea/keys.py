"""The mission key: one secret per mission, shared by every node and robot stack of it
(docs/security.md). Only who holds it may drive the robots (the bridge's challenge-response,
pelea/bridge.py) or join the hub (ZeroMQ CURVE, pelea/transport.py).

The key file holds 32 random bytes as 64 hex digits on one line. Like ssh with its private
keys, a key file that others can read is refused: it would no longer be a secret.
Nothing here prints or sends the key; `fingerprint` is a hash that two PCs can compare.

    pelea-keys init DIR          # DIR/mission.key, created 0600
    pelea-keys fingerprint FILE  # check a copied key: both PCs must print the same
"""
import argparse
import hashlib
import hmac
import os
import stat
import sys

KEY_BYTES = 32
FILE_NAME = "mission.key"


class KeyFileError(ValueError):
    """A key file that is missing, readable by others or not a key; names the file."""


def create(path):
    """Write a new key to path (which must not exist), readable by its owner only."""
    key = os.urandom(KEY_BYTES)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        raise KeyFileError("%s exists already: a mission key is never overwritten (remove it "
                           "first if it should be replaced)" % path) from None
    with os.fdopen(fd, "w") as f:
        f.write(key.hex() + "\n")
    return key


def load(path):
    """The key (bytes) in path; raises KeyFileError naming what is wrong."""
    try:
        info = os.stat(path)
        with open(path) as f:
            text = f.read(4 * KEY_BYTES)
    except OSError as e:
        raise KeyFileError("mission key %s: %s" % (path, e.strerror)) from None
    if info.st_mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise KeyFileError("mission key %s can be read by others (mode %03o): chmod 600 %s"
                           % (path, stat.S_IMODE(info.st_mode), path))
    digits = text.strip()
    try:
        key = bytes.fromhex(digits)
    except ValueError:
        key = b""
    if len(key) != KEY_BYTES:
        raise KeyFileError("mission key %s is not a key: it must hold %d hex digits on one "
                           "line (pelea-keys init makes one)" % (path, 2 * KEY_BYTES))
    return key


def fingerprint(key):
    """A short, public name of the key: the start of its SHA-256, in groups of four."""
    digest = hashlib.sha256(b"p3dx_sokoban mission key fingerprint\n" + key).hexdigest()[:16]
    return ":".join(digest[i:i + 4] for i in range(0, 16, 4))


def derive(key, purpose):
    """32 bytes for one purpose (e.g. the hub's CURVE secret), from the mission key: the
    parts of a mission need one file only, and no derived secret reveals another."""
    return hmac.new(key, b"p3dx_sokoban " + purpose.encode(), hashlib.sha256).digest()


def main(argv=None):
    parser = argparse.ArgumentParser(prog="pelea-keys", description="the mission key")
    sub = parser.add_subparsers(dest="command", required=True)
    init = sub.add_parser("init", help="create DIR/%s (0600)" % FILE_NAME)
    init.add_argument("dir")
    check = sub.add_parser("fingerprint", help="check a key file and print its fingerprint")
    check.add_argument("file")
    args = parser.parse_args(argv)
    try:
        if args.command == "init":
            os.makedirs(args.dir, exist_ok=True)
            path = os.path.join(args.dir, FILE_NAME)
            key = create(path)
        else:
            path = args.file
            key = load(path)
    except KeyFileError as e:
        print("pelea-keys: %s" % e, file=sys.stderr)
        return 2
    print("%s  fingerprint %s" % (path, fingerprint(key)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
