// Small BVH texts for the motion tests.
#pragma once

#include <string>

namespace mojo::test {

// A 3-joint chain in centimetres with mixed rotation orders, an End Site and 4 frames.
inline std::string smallBvh(const std::string& eol = "\n") {
  std::string s =
      "HIERARCHY\n"
      "ROOT Hips\n"
      "{\n"
      "\tOFFSET 0 0 0\n"
      "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      "\tJOINT Spine\n"
      "\t{\n"
      "\t\tOFFSET 0 50 0\n"
      "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
      "\t\tJOINT Head\n"
      "\t\t{\n"
      "\t\t\tOFFSET 0 60 5\n"
      "\t\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "\t\t\tEnd Site\n"
      "\t\t\t{\n"
      "\t\t\t\tOFFSET 0 20 0\n"
      "\t\t\t}\n"
      "\t\t}\n"
      "\t}\n"
      "\tJOINT LeftUpLeg\n"
      "\t{\n"
      "\t\tOFFSET 10 -5 0\n"
      "\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n"
      "\t\tEnd Site\n"
      "\t\t{\n"
      "\t\t\tOFFSET 0 -90 0\n"
      "\t\t}\n"
      "\t}\n"
      "}\n"
      "MOTION\n"
      "Frames: 4\n"
      "Frame Time: 0.0083333\n"
      "0 95 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
      "1 95 0 10 20 30 5 -5 10 1 2 3 -30 0 0\n"
      "2 96 1 20 40 60 10 -10 20 2 4 6 -60 0 0\n"
      "3 97 2 30 60 89 15 -15 30 3 6 9 -90 10 0\n";
  if (eol == "\n") return s;
  std::string out;
  for (char c : s) {
    if (c == '\n')
      out += eol;
    else
      out += c;
  }
  return out;
}

}  // namespace mojo::test
