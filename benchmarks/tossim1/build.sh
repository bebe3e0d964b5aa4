#!/bin/sh
# Build the TOSSIM 1.x applications of benchmarks/tossim1 (and the unmodified
# CntToLedsAndRfm) for `make pc` into $WORK/apps, the layout that
# benchmarks/tossim1_real.py expects:
#   $WORK/apps/LinkProbe/build/pc/main.exe          (4-byte payload)
#   $WORK/apps/LinkProbe-L<n>/build/pc/main.exe     (n-byte payload, n in $LENGTHS)
#   $WORK/apps/CntToLedsAndRfmLog/build/pc/main.exe
#   $WORK/apps/CntToLedsAndRfmTx/build/pc/main.exe
#   $WORK/apps/CntToLedsAndRfm/build/pc/main.exe    (copied from tinyos-1.x/apps)
# Needs $WORK/env.sh from docs/tossim1.md (TOSROOT, MAKERULES, PATH with ncc).
set -eu
: "${WORK:?set WORK to the TOSSIM 1.x build root}"
. "$WORK/env.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
FLAGS="-D_Float128=double -fgnu89-inline"
LENGTHS=${LENGTHS:-"12 29"}
mkdir -p "$WORK/apps"
ln -sf "$MAKERULES" "$WORK/apps/Makerules"   # for the unmodified app's "include ../Makerules"
build() {  # build NAME SOURCE_DIR EXTRA_CFLAGS
  rm -rf "$WORK/apps/$1"
  cp -r "$2" "$WORK/apps/$1"
  (cd "$WORK/apps/$1" && nice -n 15 make pc CFLAGS="$FLAGS $3" > build.log 2>&1) ||
    { echo "build of $1 failed: see $WORK/apps/$1/build.log" >&2; exit 1; }
  echo "built $WORK/apps/$1/build/pc/main.exe"
}
build LinkProbe "$HERE/LinkProbe" ""
for n in $LENGTHS; do
  build "LinkProbe-L$n" "$HERE/LinkProbe" "-DLINKPROBE_LEN=$n"
done
build CntToLedsAndRfmLog "$HERE/CntToLedsAndRfmLog" ""
build CntToLedsAndRfmTx "$HERE/CntToLedsAndRfmTx" ""
build CntToLedsAndRfm "$TOSROOT/apps/CntToLedsAndRfm" ""
