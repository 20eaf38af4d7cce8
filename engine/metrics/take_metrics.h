// How a take holds up over time (docs/evaluation.md, "Takes"): per segment of its continuation
// (5 s by default), whether the body stays upright, skates, sinks into the floor, travels or
// stands still, and whether the seams between kept futures pop. All from the take's markers and
// joints (engine/export/take_file.h: world metres, Y up, the floor at y = 0).
#pragma once

#include <string>
#include <vector>

#include "engine/export/take_file.h"
#include "engine/io/error.h"

namespace mojo::engine {

struct TakeMetricsOptions {
  double segment_seconds = 5;  // the continuation is reported in segments of this length
  // Upright: the head joint (15) at least this share of the source's median height above the
  // lower ankle (joints 7, 8).
  double upright_share = 0.8;
  // Standing still: the markers' mean displacement from the previous frame below this (metres
  // per second; 0.15 m/s = 1 cm a frame at 15 fps).
  double still_speed = 0.15;
};

struct TakeSegmentStats {
  int first = 0, frames = 0;  // take frames [first, first + frames)
  double head_height = 0;     // median head-over-lower-ankle height, metres
  double upright = 0;         // share of frames upright (options.upright_share)
  double skating = 0;         // foot-skating ratio (heels low and both sliding; motion_metrics.h)
  double ground_penetration = 0;  // mean depth of the lowest marker below the floor, metres
  double travel = 0;              // horizontal path length of the pelvis, metres
  double still = 0;               // share of frames standing still
};

struct TakeStats {
  double source_head_height = 0;  // median over the source frames, metres
  std::vector<TakeSegmentStats> segments;
  TakeSegmentStats continuation;  // all frames after the source
  // Seams: the largest marker step (metres between consecutive frames) across each seam, and
  // the 99th percentile of the same steps between frames inside kept futures; likewise for the
  // change of a marker's step (its second difference: a velocity pop).
  std::vector<double> seam_steps, seam_accels;
  double inside_step_p99 = 0, inside_accel_p99 = 0;
};

// The take's markers must include LHEE and RHEE (CMU41, SSM2_67) for skating (else 0).
Expected<TakeStats> takeStats(const Take& take, const TakeMetricsOptions& options = {});

}  // namespace mojo::engine
