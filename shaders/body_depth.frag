#version 330 core
// Depth only: the colour writes are masked off during the pre-pass.
out vec4 fragColor;
void main() { fragColor = vec4(0.0); }
