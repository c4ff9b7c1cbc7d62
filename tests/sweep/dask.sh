# Sourced by tests/sweep/sweep.sh and tests/tune/tune.sh: a Dask cluster on 127.0.0.1 for one
# test (loopback only; the ports are free ones). Needs PY and OUT; exports PYTHONPATH so that
# the workers import sil/analysis/nao_sil/sweep/worker.py from this checkout.
#   dask_start N THREADS   the scheduler and N workers of THREADS threads, in the background;
#                          sets DASK_URL
#   dask_wait N            returns once N workers are connected (fails after 20 s)
#   dask_stop [PID ...]    the given processes and the workers first, then the scheduler;
#                          whatever has not ended 3 s later is killed (a worker that lost its
#                          scheduler may ignore SIGTERM while it tries to reconnect)
DASK_SCHED= DASK_WORKERS=
dask_start() {
  _port=$($PY -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  _dport=$($PY -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  export PYTHONPATH="$(pwd)/sil/analysis${PYTHONPATH:+:$PYTHONPATH}"
  export DASK_DISTRIBUTED__WORKER__DAEMON=False
  DASK_URL="tcp://127.0.0.1:$_port"
  dask-scheduler --host 127.0.0.1 --port "$_port" --dashboard-address "127.0.0.1:$_dport" --no-show \
    > "$OUT/scheduler.log" 2>&1 &
  DASK_SCHED=$!
  _w=1
  while [ $_w -le "$1" ]; do
    dask-worker "$DASK_URL" --host 127.0.0.1 --nthreads "$2" --no-nanny --no-dashboard \
      --local-directory "$OUT/dask-w$_w" > "$OUT/worker$_w.log" 2>&1 &
    DASK_WORKERS="$DASK_WORKERS $!"
    _w=$((_w + 1))
  done
}
dask_wait() {
  $PY - "$DASK_URL" "$1" <<'PYEOF' || { cat "$OUT/scheduler.log"; return 1; }
import sys, distributed
c = distributed.Client(sys.argv[1], timeout="20s")
c.wait_for_workers(int(sys.argv[2]), timeout=20)
c.close()
PYEOF
}
dask_stop() {
  _all="$* $DASK_WORKERS $DASK_SCHED"
  for p in $_all; do kill "$p" 2>/dev/null; done
  for i in 1 2 3 4 5 6; do
    _alive=; for p in $_all; do kill -0 "$p" 2>/dev/null && _alive=1; done
    [ -z "$_alive" ] && break; sleep 0.5
  done
  for p in $_all; do kill -9 "$p" 2>/dev/null; done
  wait 2>/dev/null
  DASK_WORKERS= DASK_SCHED=
}
