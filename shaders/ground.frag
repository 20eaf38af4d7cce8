#version 330 core
// A grid every uSpacing metres (every 5th line stronger), faded with distance from the centre,
// darkened by soft contact shadows: uShadows[i] = (x, z, radius, strength).
in vec3 vWorld;
uniform vec3 uCenter;
uniform float uExtent;
uniform float uSpacing;
uniform vec4 uFloorColor;
uniform vec4 uLineColor;
uniform vec4 uShadows[64];
uniform int uShadowCount;
out vec4 fragColor;
float gridLine(vec2 p, float spacing) {
  vec2 g = abs(fract(p / spacing - 0.5) - 0.5) / fwidth(p / spacing);
  return 1.0 - min(min(g.x, g.y), 1.0);
}
void main() {
  vec2 p = vWorld.xz;
  float minor = gridLine(p, uSpacing);
  float major = gridLine(p, 5.0 * uSpacing);
  float fade = 1.0 - smoothstep(0.55 * uExtent, uExtent, length(p - uCenter.xz));
  vec3 c = uFloorColor.rgb;
  c = mix(c, uLineColor.rgb, max(minor * 0.45, major) * uLineColor.a * fade);
  float shade = 1.0;
  for (int i = 0; i < uShadowCount; ++i) {
    float r = length(p - uShadows[i].xy) / uShadows[i].z;
    shade *= 1.0 - uShadows[i].w * exp(-2.5 * r * r);
  }
  fragColor = vec4(c * shade, uFloorColor.a * fade);
}
