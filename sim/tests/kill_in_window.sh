# Sourced by the resume tests: kill_in_window DIR COMMAND... runs COMMAND in the background and
# kills it with SIGKILL once DIR holds a checkpoint and a trajectory of a few frames (the
# measuring window has started), or after 6 s.
kill_in_window() {
  local dir=$1
  shift
  "$@" &
  local pid=$!
  for _ in $(seq 1 600); do
    if [ -f "$dir/checkpoint.h5" ] && [ "$(stat -c %s "$dir/trajectory.h5" 2>/dev/null || echo 0)" -gt 400000 ]; then
      break
    fi
    sleep 0.01
  done
  kill -KILL "$pid"
  wait "$pid" 2>/dev/null || true
}
