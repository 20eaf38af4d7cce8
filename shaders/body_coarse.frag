#version 330 core
// The coarse display bodies: the colour lit per vertex (body_coarse.vert).
in vec4 vColor;
out vec4 fragColor;
void main() { fragColor = vColor; }
