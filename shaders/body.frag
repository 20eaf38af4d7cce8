#version 330 core
// Bodies: one colour per body, or the error colour map (blue 0 m .. red >= 0.5 m, the markers'
// ramp in app/studio/scene_builder.cpp) when uErrorMap is set.
in vec3 vNormal;
in vec3 vWorld;
in float vError;
uniform vec4 uColor;
uniform int uErrorMap;
uniform vec3 uEye;
out vec4 fragColor;
vec3 errorRamp(float metres) {
  float t = clamp(metres / 0.5, 0.0, 1.0) * 4.0;
  vec3 c0 = vec3(0.15, 0.3, 0.95), c1 = vec3(0.1, 0.8, 0.9), c2 = vec3(0.2, 0.8, 0.2);
  vec3 c3 = vec3(0.95, 0.85, 0.1), c4 = vec3(0.9, 0.15, 0.1);
  if (t < 1.0) return mix(c0, c1, t);
  if (t < 2.0) return mix(c1, c2, t - 1.0);
  if (t < 3.0) return mix(c2, c3, t - 2.0);
  return mix(c3, c4, t - 3.0);
}
void main() {
  vec3 base = uErrorMap != 0 ? errorRamp(vError) : uColor.rgb;
  vec3 n = normalize(vNormal);
  vec3 v = normalize(uEye - vWorld);
  if (dot(n, v) < 0.0) n = -n;
  vec3 key = normalize(vec3(0.4, 0.9, 0.5));
  vec3 fill = normalize(vec3(-0.6, 0.4, -0.3));
  float hemi = 0.5 + 0.5 * n.y;
  vec3 ambient = mix(vec3(0.28, 0.27, 0.26), vec3(0.42, 0.44, 0.48), hemi);
  float d = max(dot(n, key), 0.0) * 0.65 + max(dot(n, fill), 0.0) * 0.2;
  float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * 0.15;
  vec3 h = normalize(key + v);
  float spec = pow(max(dot(n, h), 0.0), 32.0) * 0.12;
  fragColor = vec4(base * (ambient + d) + vec3(rim + spec), uColor.a);
}
