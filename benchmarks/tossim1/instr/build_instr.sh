#!/bin/sh
# Build CntInstr: benchmarks/tossim1/CntToLedsAndRfmTx with local copies of TinyOS 1.x's pc SpiByteFifoC,
# MicaHighSpeedRadioM and ChannelMonC (an app directory's files shadow the platform's) that print, on DBG_USR2:
#   I X1 / I X0 t=T      the mote's radio starts / stops putting bits on the air (frames, acks, zero acks)
#   I PRE t=T            ChannelMonC's preamble test matched (start-symbol search begins)
#   I PREX t=T           the search ran out (back to idle)
#   I CMS t=T            startSymbolSearch(): the channel monitor restarts
#   I MD st=S t=T        macDelay (a send begins its backoff)
#   I CRC ok=.. len=.. addr=.. type=.. d2=.. d3=.. t=T   MicaHighSpeedRadioM's CRC decision
#   I RXD t=T            the ack slot is over
# The prints draw no random numbers: per-link counts equal the unmodified app's (checked on seeds 1-3).
# Usage: WORK=/work/tossim1-build sh build_instr.sh   ->  $WORK/apps-l100/CntInstr/build/pc/main.exe
# Run:   DBG=usr1,usr2 unshare -n .../main.exe -t=60 -seed=N -rf=grid10x10-10ft-seed1.nss 100 > out.txt
set -eu
: "${WORK:?set WORK to the TOSSIM 1.x build root}"
. "$WORK/env.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
D=$WORK/apps-l100/CntInstr
P=$TOSROOT/tos/platform/pc
rm -rf "$D"; mkdir -p "$WORK/apps-l100"
cp -r "$HERE/../CntToLedsAndRfmTx" "$D"
cp "$P/SpiByteFifoC.nc" "$P/MicaHighSpeedRadioM.nc" "$P/ChannelMonC.nc" "$D/"
ln -sf "$MAKERULES" "$WORK/apps-l100/Makerules"
(cd "$D" && python3 "$HERE/patch_instr.py")
(cd "$D" && nice -n 15 make pc CFLAGS="-D_Float128=double -fgnu89-inline" > build.log 2>&1) ||
  { echo "build failed: $D/build.log" >&2; exit 1; }
echo "built $D/build/pc/main.exe"
