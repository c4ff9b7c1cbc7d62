#!/bin/sh
# A script run by an interpreter without numpy says what is missing and exits 2 (instead
# of a traceback). -S hides Debian's dist-packages, as another python3 first on PATH would.
PY=${PYTHON:-/usr/bin/python3}
out=$("$PY" -S sil/analysis/sil-metrics build/no-such-run 2>&1); rc=$?
if [ $rc -eq 2 ] && printf '%s' "$out" | grep -q "cannot import numpy.*python3-numpy"; then
  echo "test_pyneeds: sil-metrics without numpy: exit 2, names python3-numpy"
else
  echo "test_pyneeds: expected exit 2 naming python3-numpy, got $rc: $out"; exit 1
fi
