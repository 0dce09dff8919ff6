# Sourced by the resume tests: kill_in_window DIR COMMAND... runs COMMAND in the background and
# kills it with SIGKILL once DIR/checkpoint.h5 counts at least 3 frames of the measuring window
# (give COMMAND --checkpoint-every 0, so that every frame has its checkpoint), or after 6 s.
# A resume then continues a trajectory that holds frames, not only the preparation.
kill_in_window() {
  local dir=$1
  shift
  "$@" &
  local pid=$!
  local frames
  for _ in $(seq 1 600); do
    frames=$(h5dump -a /frames "$dir/checkpoint.h5" 2>/dev/null | sed -n 's/^ *(0): *\([0-9]*\).*/\1/p' || true)
    [ "${frames:-0}" -ge 3 ] && break
    sleep 0.01
  done
  kill -KILL "$pid"
  wait "$pid" 2>/dev/null || true
}
