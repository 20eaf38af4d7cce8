#version 330 core
// Bodies: the shared lighting with one colour per body (vColor is unused).
in vec3 vNormal;
in vec3 vWorld;
uniform vec4 uColor;
uniform vec3 uEye;
out vec4 fragColor;
void main() {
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
  fragColor = vec4(uColor.rgb * (ambient + d) + vec3(rim + spec), uColor.a);
}
