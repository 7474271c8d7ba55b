#!/usr/bin/env bash
# Times the README's set-up commands on a fresh Debian 12 machine: a throw-away root made by
# debootstrap (minbase, plus what a new machine of this project's kind already has: build-essential,
# cmake, git, python3), a clean clone of this checkout's HEAD in it, and each command run there under
# chroot, timed (wall clock, and the CPU time of all its processes, which a loaded machine does not
# change). Needs root; installs debootstrap (scripts/setup.sh measure) and leaves this machine's
# other packages alone. The base root is kept as ROOT.base.tar, so a second measurement starts from the same state.
#   scripts/measure-fresh.sh [ROOT] [COMMAND...]
#   (defaults: /var/tmp/wvs-fresh-root, then "bash scripts/run.sh" "bash scripts/test.sh")
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
root="${1:-/var/tmp/wvs-fresh-root}"
shift || true
commands=("$@")
if ((${#commands[@]} == 0)); then commands=("bash scripts/run.sh" "bash scripts/test.sh"); fi
base="$root.base.tar"
bash "$repo/scripts/setup.sh" measure

if [[ ! -f "$base" ]]; then
  rm -rf "$root"
  debootstrap --variant=minbase bookworm "$root" http://deb.debian.org/debian > "$root.debootstrap.log"
  cp /etc/resolv.conf "$root/etc/resolv.conf"
  if [[ -f /etc/apt/sources.list.d/debian.sources ]]; then
    cp /etc/apt/sources.list.d/debian.sources "$root/etc/apt/sources.list.d/" && rm -f "$root/etc/apt/sources.list"
  fi
  chroot "$root" bash -c 'apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
    --no-install-recommends build-essential cmake git ca-certificates python3 > /dev/null && apt-get clean'
  tar -C "$(dirname "$root")" -cf "$base" "$(basename "$root")"
fi

rm -rf "$root" && tar -C "$(dirname "$root")" -xf "$base"
git clone -q "$repo" "$root/root/wvs"
# The machine's /dev (with /dev/shm, which OpenMPI's shared-memory transport needs) for the tests.
# The trap first, so that a failed mount leaves nothing mounted behind it.
trap 'umount -R "$root/dev" 2> /dev/null; umount "$root/proc" 2> /dev/null' EXIT
mount -t proc proc "$root/proc"
mount --rbind /dev "$root/dev" && mount --make-rslave "$root/dev"
echo "measure-fresh: $(git -C "$repo" rev-parse --short HEAD) on $(nproc) cores, $(date -u +%FT%TZ)"
# Each command's output goes to ROOT/root/measure-<i>.log, i = 1, 2, ...
i=0
for command in "${commands[@]}"; do
  i=$((i + 1))
  echo "== $command (load before: $(cut -d' ' -f1-3 /proc/loadavg); output: $root/root/measure-$i.log)"
  start=$SECONDS
  chroot "$root" bash -c "cd /root/wvs && TIMEFORMAT='cpu: %U s user + %S s system' && time ($command > /root/measure-$i.log 2>&1)" \
    || { tail -n 20 "$root/root/measure-$i.log"; exit 1; }
  echo "   wall: $((SECONDS - start)) s (load after: $(cut -d' ' -f1-3 /proc/loadavg))"
done
