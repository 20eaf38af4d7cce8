#version 330 core
in vec3 vNormal;
in vec3 vWorld;
in vec4 vColor;
uniform vec3 uEye;
out vec4 fragColor;
void main() {
  vec3 n = normalize(vNormal);
  vec3 v = normalize(uEye - vWorld);
  vec3 key = normalize(vec3(0.4, 0.9, 0.5));
  float d = max(dot(n, key), 0.0) * 0.6 + 0.45;
  vec3 h = normalize(key + v);
  float spec = pow(max(dot(n, h), 0.0), 24.0) * 0.25;
  fragColor = vec4(vColor.rgb * d + vec3(spec), vColor.a);
}
