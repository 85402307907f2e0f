# Turns ninja's "[finished/total elapsed]" status lines (NINJA_STATUS="[%f/%t %e] ") into a
# progress line on stderr at most every 5 s: done/total, rate, ETA. Other lines are ignored
# (the whole output is in the build log).
match($0, /^\[[0-9]+\/[0-9]+ [0-9.]+\]/) {
  split(substr($0, 2, RLENGTH - 2), a, /[\/ ]/)
  done = a[1] + 0; total = a[2] + 0; elapsed = a[3] + 0
  if (done < total && elapsed - last < 5) next
  last = elapsed
  rate = elapsed > 0 ? done / elapsed : 0
  eta = rate > 0 ? (total - done) / rate : 0
  printf "%s: %d/%d steps, %.2f steps/s, %d s elapsed, ETA %d min %02d s\n", label, done, total,
         rate, elapsed, int(eta / 60), int(eta) % 60 > "/dev/stderr"
}
