#!/usr/bin/env bash
# Regenerate docs/img/netsim-show.png: a screenshot of the real `netsim show` window
# (TkAgg) on a virtual X display, after 5 steps of foe_points with a unit of the FOE
# space clicked.
#
# Needs: Xvfb, xdotool, ImageMagick's `import`, and tkinter
#   (Debian: apt-get install -y xvfb xdotool imagemagick python3-tk).
# Run from the repository root:  bash docs/tools/screenshot_show.sh [OUT.png]
set -euo pipefail
out=${1:-docs/img/netsim-show.png}
display=:${SHOW_DISPLAY:-99}

Xvfb "$display" -screen 0 1600x1000x24 >/dev/null 2>&1 &
xvfb=$!
cleanup() { kill "$show" 2>/dev/null || true; kill "$xvfb" 2>/dev/null || true; }
show=
trap cleanup EXIT
export DISPLAY=$display MPLBACKEND=TkAgg
sleep 1

netsim show foe_points --step 5 --population foe &
show=$!
# Wait (up to 60 s) for the window, then put it at the screen's top left.
win=
for _ in $(seq 60); do
  win=$(xdotool search --name "netsim show" 2>/dev/null | head -n1 || true)
  [ -n "$win" ] && break
  sleep 1
done
[ -n "$win" ] || { echo "screenshot_show.sh: no netsim show window appeared" >&2; exit 1; }
xdotool windowmove "$win" 0 0
sleep 2
# Click the marked winner of the FOE space (foe_x=50, foe_y=75 px), the pixel it has in the
# 1250 x 831 window TkAgg opens on Xvfb's default 96 dpi screen; the text panel then shows
# that unit's inspection.  Override with CLICK_X / CLICK_Y for another screen.
xdotool mousemove --window "$win" "${CLICK_X:-309}" "${CLICK_Y:-346}" click 1
# The inspection is drawn on the next idle of the Tk loop; on a busy machine that can
# take seconds.
sleep "${AFTER_CLICK:-6}"
geom=$(xdotool getwindowgeometry "$win" | awk '/Geometry/ {print $2}')
import -window root -crop "${geom}+0+0" "$out"
echo "wrote $out ($geom)"
