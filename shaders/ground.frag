#version 330 core
// A grid every uSpacing metres (every 5th line stronger), faded with distance from the centre.
// The contact shadows are drawn over it afterwards (shadow.vert/frag), each only where it falls.
in vec3 vWorld;
uniform vec3 uCenter;
uniform float uExtent;
uniform float uSpacing;
uniform vec4 uFloorColor;
uniform vec4 uLineColor;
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
  fragColor = vec4(c, uFloorColor.a * fade);
}
