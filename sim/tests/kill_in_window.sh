# Sourced by the resume tests: kill_in_window DIR COMMAND... runs COMMAND in the background and
# kills it with SIGKILL once DIR/checkpoint.h5 counts at least 3 frames of the measuring window
# (give COMMAND --checkpoint-every 0, so that every frame has its checkpoint), or after about 10 s.
# A resume then continues a trajectory that holds frames, not only the preparation. The
# checkpoint is read (h5dump) only once the trajectory exists, and at most every 50 ms: the
# polling must not slow the run it waits for.
kill_in_window() {
  local dir=$1
  shift
  "$@" &
  local pid=$!
  local frames
  for _ in $(seq 1 500); do
    if [ -f "$dir/trajectory.h5" ]; then
      frames=$(h5dump -a /frames "$dir/checkpoint.h5" 2>/dev/null | sed -n 's/^ *(0): *\([0-9]*\).*/\1/p' || true)
      [ "${frames:-0}" -ge 3 ] && break
      sleep 0.05
    else
      sleep 0.02
    fi
  done
  kill -KILL "$pid"
  wait "$pid" 2>/dev/null || true
}
