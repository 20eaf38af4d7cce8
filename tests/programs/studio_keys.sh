#!/bin/bash
# Run under Xvfb by tests/programs/mojo_studio_test.cpp: the Studio at about 2 frames per second
# (--frame-delay 400, K = 50) gets quick key taps (xdotool, 12 ms from press to release, so a
# press and its release fall between two frames): G opens Go to frame, "12" and Return set the
# frame, Ctrl+Q quits, and the settings saved at exit must hold frame 12.
# Usage: studio_keys.sh MOJO_STUDIO_BINARY FOLDER
set -u
STUDIO=$1; DIR=$2
"$STUDIO" --samples 50 --frame 40 --settings "$DIR/s.json" --log "$DIR/log.txt" --quit-after 100 --frame-delay 400 > "$DIR/out.txt" 2>&1 &
pid=$!
wid=""
for i in $(seq 1 100); do
  wid=$(xdotool search --onlyvisible --name "MOJO Studio" 2>/dev/null | head -1)
  [ -n "$wid" ] && break
  sleep 0.2
done
[ -z "$wid" ] && { echo "no window"; kill $pid; exit 3; }
sleep 8; true  # the model, the clip and the first prediction load meanwhile (slower under load)
xdotool windowfocus --sync "$wid" 2>/dev/null; xdotool mousemove --window "$wid" 800 300; xdotool key g
sleep 3
xdotool type --delay 5 "12"
xdotool key Return
sleep 3
xdotool key ctrl+q
wait $pid
echo "exit $?"
