#version 330 core
// The factor the ground's colour is multiplied by (blending: destination x source colour).
in vec2 vOffset;
uniform vec4 uShadow;
out vec4 fragColor;
void main() {
  float r2 = dot(vOffset, vOffset);
  fragColor = vec4(vec3(1.0 - uShadow.w * exp(-2.5 * r2)), 1.0);
}
