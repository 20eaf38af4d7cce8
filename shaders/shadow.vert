#version 330 core
// One soft contact shadow on the ground: a square of half size 1.5 radius around its centre in the
// plane y = uHeight (metres), where the darkening exp(-2.5 r^2) has fallen below 0.5 %.
layout(location = 0) in vec2 aCorner;
uniform mat4 uViewProj;
uniform vec4 uShadow;  // (x, z, radius, strength)
uniform float uHeight;
out vec2 vOffset;  // from the centre, in radii
void main() {
  vOffset = 1.5 * aCorner;
  vec3 p = vec3(uShadow.x + vOffset.x * uShadow.z, uHeight, uShadow.y + vOffset.y * uShadow.z);
  gl_Position = uViewProj * vec4(p, 1.0);
}
