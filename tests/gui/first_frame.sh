# Sourced by the window tests. wait_for_first_frame: waits (60 s at most) until the tool,
# started in the background as $pid, writes its --ready-file $work/ready, then finds and
# focuses its window as $win. Stops the test with the tool's log if it exits or never draws.
wait_for_first_frame() {
  for _ in $(seq 1 600); do
    [ -f "$work/ready" ] && break
    kill -0 "$pid" 2>/dev/null || { cat "$work/vantage.log"; echo "vantage exited early"; exit 1; }
    sleep 0.1
  done
  [ -f "$work/ready" ] || { cat "$work/vantage.log"; echo "no frame within 60 s"; exit 1; }
  win=$(xdotool search --sync --name "Vantage" | head -n 1)
  xdotool windowfocus --sync "$win" || true
}
