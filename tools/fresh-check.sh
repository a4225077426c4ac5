#!/bin/bash
# The newcomer's check: a minimal Debian 12 root (debootstrap minbase, then git and
# ca-certificates only), a plain clone of this repository inside it with nothing beside it,
# and the README's two commands run there as root. Prints each command's exit status and
# wall time, and the test summary line; exits 0 only when both commands exit 0.
#
#   sudo tools/fresh-check.sh                   # the committed HEAD of this clone
#   sudo tools/fresh-check.sh --repo URL|PATH   # another clone or branch source
#        --root DIR     where the root is built (default /var/tmp/p3dx-fresh-root; wiped first)
#        --mirror URL   Debian mirror (default: the first one in this machine's apt sources)
#        --keep         leave the root in place afterwards (to look inside)
#
# Needs root (debootstrap, chroot, mounts), the Debian mirror and PyPI. The host's CA bundle
# is copied into the root for pip (a proxy's CA may be in it); nothing else of the host is.
set -eo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SOURCE="$REPO"
ROOT_DIR=/var/tmp/p3dx-fresh-root
MIRROR=""
KEEP=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --repo) SOURCE="$2"; shift 2 ;;
    --root) ROOT_DIR="$2"; shift 2 ;;
    --mirror) MIRROR="$2"; shift 2 ;;
    --keep) KEEP=1; shift ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "fresh-check: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$(id -u)" == 0 ]] || { echo "fresh-check: run as root (debootstrap and chroot need it)" >&2; exit 2; }

log() { echo "[fresh-check] $*"; }

host_mirror() {
  # deb822 sources first (Debian 12's default), then the one-line format
  local uri
  uri="$(grep -hs '^URIs:' /etc/apt/sources.list.d/*.sources | grep -v security | head -n1 | awk '{print $2}')"
  [[ -n "$uri" ]] || uri="$(grep -hs '^deb ' /etc/apt/sources.list /etc/apt/sources.list.d/*.list \
                            | grep -v security | head -n1 | awk '{print $2}')"
  echo "$uri"
}

if ! command -v debootstrap >/dev/null; then
  log "installing debootstrap on this machine"
  apt-get update -q >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -q debootstrap >/dev/null
fi
[[ -n "$MIRROR" ]] || MIRROR="$(host_mirror)"
[[ -n "$MIRROR" ]] || { echo "fresh-check: no Debian mirror in this machine's apt sources; pass --mirror" >&2; exit 2; }

MOUNTS=()
unmount_all_below() {  # every mount at or below a folder, deepest first (ip netns adds its own)
  local m
  for m in $(awk -v root="$1" '$2 == root || index($2, root "/") == 1 {print $2}' /proc/mounts | sort -r); do
    umount -l "$m" 2>/dev/null || true
  done
}
cleanup() {
  local i
  for ((i=${#MOUNTS[@]}-1; i>=0; i--)); do umount -R -l "${MOUNTS[i]}" 2>/dev/null || true; done
  unmount_all_below "$ROOT_DIR"
  # --one-file-system: never into a mount that is somehow still there (the host's /dev)
  if [[ $KEEP == 0 ]]; then rm -rf --one-file-system "$ROOT_DIR"; fi
}
trap cleanup EXIT

bind() {  # bind TARGET-IN-ROOT [mount args...]
  local target="$ROOT_DIR$1"; shift
  mkdir -p "$target"
  mount "$@" "$target"
  MOUNTS+=("$target")
}

unmount_all_below "$ROOT_DIR"                     # an earlier run's, if it was killed
rm -rf --one-file-system "$ROOT_DIR"
mkdir -p "$ROOT_DIR"
start=$SECONDS
log "debootstrap --variant=minbase bookworm $ROOT_DIR ($MIRROR)"
debootstrap --variant=minbase bookworm "$ROOT_DIR" "$MIRROR" >"$ROOT_DIR.debootstrap.log" 2>&1 || {
  tail -n 20 "$ROOT_DIR.debootstrap.log"; echo "fresh-check: debootstrap failed" >&2; exit 1; }
log "minimal root built in $((SECONDS - start)) s"

# the root is a mount point, as / is on a booted system ('ip netns' remounts / as a slave)
mount --bind "$ROOT_DIR" "$ROOT_DIR"
MOUNTS+=("$ROOT_DIR")
bind /proc -t proc proc
bind /sys -t sysfs sysfs
bind /dev --rbind /dev          # with /dev/pts (the simulator's ptys) and /dev/shm
mount --make-rslave "$ROOT_DIR/dev"
cp /etc/resolv.conf "$ROOT_DIR/etc/resolv.conf"
# the same package sources as this machine (main, updates, security), as an installed Debian has
rm -f "$ROOT_DIR/etc/apt/sources.list"          # debootstrap's, main only
cp -a /etc/apt/sources.list.d/. "$ROOT_DIR/etc/apt/sources.list.d/" 2>/dev/null || true
if [[ -f /etc/apt/sources.list ]]; then cp /etc/apt/sources.list "$ROOT_DIR/etc/apt/sources.list"; fi
cp /etc/ssl/certs/ca-certificates.crt "$ROOT_DIR/host-ca-bundle.crt" 2>/dev/null || true

in_root() {
  chroot "$ROOT_DIR" /usr/bin/env -i HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    LANG=C.UTF-8 TERM=dumb DEBIAN_FRONTEND=noninteractive \
    PIP_CERT=/host-ca-bundle.crt SSL_CERT_FILE=/host-ca-bundle.crt REQUESTS_CA_BUNDLE=/host-ca-bundle.crt \
    /bin/bash -c "$1"
}

log "apt-get install git ca-certificates (the only additions to minbase)"
in_root "apt-get update -q >/dev/null && apt-get install -y -q --no-install-recommends git ca-certificates >/dev/null"
git clone -q "$SOURCE" "$ROOT_DIR/root/p3dx_sokoban"
log "cloned $(git -C "$ROOT_DIR/root/p3dx_sokoban" log -1 --format='%h %s' | cut -c1-70)"

run() {  # run NAME COMMAND: prints the command's output to a log, then its status and time
  local name="$1" cmd="$2" t0=$SECONDS status=0
  log "running '$cmd' in the fresh root (output in $ROOT_DIR.$name.log)"
  in_root "cd /root/p3dx_sokoban && $cmd" >"$ROOT_DIR.$name.log" 2>&1 </dev/null || status=$?
  tail -n 6 "$ROOT_DIR.$name.log" | sed "s/^/    $name| /"
  eval "${name}_status=$status; ${name}_time=$((SECONDS - t0))"
}

run demo tools/demo.sh
run test tools/test.sh
summary="$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$ROOT_DIR.test.log" | tail -n1 || true)"

echo
log "tools/demo.sh: exit $demo_status, $demo_time s"
log "tools/test.sh: exit $test_status, $test_time s, ${summary:-no summary line}"
[[ $demo_status == 0 && $test_status == 0 ]]
