#version 330 core
// The coarse display bodies (overlaid samples): body.vert's skinning with body.frag's lighting
// evaluated per vertex (Gouraud), so a software rasteriser shades each pixel with one
// interpolated colour. Same uniforms as body.vert/body.frag.
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in uvec4 aJoints;
layout(location = 3) in vec4 aWeights;
uniform vec4 uBones[3 * 64];
uniform vec4 uTruthBones[3 * 64];
uniform int uErrorMap;
uniform mat4 uViewProj;
uniform vec4 uColor;
uniform vec3 uEye;
out vec4 vColor;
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
  vec4 r0 = vec4(0.0), r1 = vec4(0.0), r2 = vec4(0.0);
  for (int i = 0; i < 4; ++i) {
    int j = int(aJoints[i]);
    r0 += aWeights[i] * uBones[3 * j];
    r1 += aWeights[i] * uBones[3 * j + 1];
    r2 += aWeights[i] * uBones[3 * j + 2];
  }
  vec4 p = vec4(aPosition, 1.0);
  vec3 world = vec3(dot(r0, p), dot(r1, p), dot(r2, p));
  vec3 n = normalize(vec3(dot(r0.xyz, aNormal), dot(r1.xyz, aNormal), dot(r2.xyz, aNormal)));
  vec3 base = uColor.rgb;
  if (uErrorMap != 0) {
    vec4 t0 = vec4(0.0), t1 = vec4(0.0), t2 = vec4(0.0);
    for (int i = 0; i < 4; ++i) {
      int j = int(aJoints[i]);
      t0 += aWeights[i] * uTruthBones[3 * j];
      t1 += aWeights[i] * uTruthBones[3 * j + 1];
      t2 += aWeights[i] * uTruthBones[3 * j + 2];
    }
    base = errorRamp(distance(world, vec3(dot(t0, p), dot(t1, p), dot(t2, p))));
  }
  vec3 v = normalize(uEye - world);
  if (dot(n, v) < 0.0) n = -n;
  vec3 key = normalize(vec3(0.4, 0.9, 0.5));
  vec3 fill = normalize(vec3(-0.6, 0.4, -0.3));
  float hemi = 0.5 + 0.5 * n.y;
  vec3 ambient = mix(vec3(0.28, 0.27, 0.26), vec3(0.42, 0.44, 0.48), hemi);
  float d = max(dot(n, key), 0.0) * 0.65 + max(dot(n, fill), 0.0) * 0.2;
  float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * 0.15;
  vec3 h = normalize(key + v);
  float spec = pow(max(dot(n, h), 0.0), 32.0) * 0.12;
  vColor = vec4(base * (ambient + d) + vec3(rim + spec), uColor.a);
  gl_Position = uViewProj * vec4(world, 1.0);
}
