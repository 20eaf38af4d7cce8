// The kind of motion a clip holds, from its file name (ACCAD's "Male2_B3_Walk", CMU's and HDM05's
// descriptive names): the first group of the table below with a keyword at the start of a word of
// the name (case-insensitive; a word starts at the name's start, after a non-letter or at a
// capital: "Male2_C6_StandToRunBackwards" holds "Run", "Transition" holds no "sit"), else
// "other"; a file name in no group takes its folder's ("walking/07.bvh" is a walk). Coarse by
// design (a "WalkToCrouch" clip is a walk): it lets `mojo eval` report travel, errors and CMD per
// category, so a model that keeps moving on walks but freezes on runs is seen. The table's order
// decides between groups ("RunToWalk" is a run).
//
//   run      run, jog, sprint
//   walk     walk, step, stroll, march, advance, retreat
//   jump     jump, hop, skip, leap
//   pick up  pick, lift, carry, box (not "boxing")
//   strike   kick, punch, jab, hook, uppercut, block, roundhouse, crescent, capoeira, fight,
//            boxing, dodge, duck, spin
//   ground   crawl, lie, crouch, kneel, sit, roll, squat
//   other    everything else (gestures, standing, turning in place, bows, taunts, ...)
#pragma once

#include <string>
#include <vector>

namespace mojo::engine {

// One of motionCategories(); `clip_path` may be a path (its last two components are read).
std::string motionCategory(const std::string& clip_path);

// Every category in table order ("run", ..., "other").
const std::vector<std::string>& motionCategories();

}  // namespace mojo::engine
