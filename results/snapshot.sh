# Sourced by the device scripts: a snapshot of a run folder into $OUT every 60 s while a
# long command runs. The device may grant less time than asked (a late start on a session's
# last seconds), and what is under $OUT when it stops a command still comes back.
#   snapshot_start NAME ROOT   # ROOT and ROOT.* (log, time, rc), without compile caches,
#                              # as $OUT/NAME.partial.tgz, replaced whole by mv
#   ...
#   snapshot_stop NAME         # once the final tar is written: the partial one goes
snapshot_start() {
  local name=$1 root=$2
  ( while sleep 60; do  # ROOT.* is expanded anew each time: its files appear as the run goes
      tar czf "$OUT/.partial.tgz" --exclude=jaxcache "$root" "$root".* 2>/dev/null
      [ -s "$OUT/.partial.tgz" ] && mv "$OUT/.partial.tgz" "$OUT/$name.partial.tgz"
    done ) &
  SNAPSHOT_PID=$!
}
snapshot_stop() {
  pkill -P "$SNAPSHOT_PID" 2>/dev/null; kill "$SNAPSHOT_PID" 2>/dev/null
  rm -f "$OUT/$1.partial.tgz" "$OUT/.partial.tgz"
}
