#version 330 core
// Linear blend skinning of the shaped rest mesh (metres, body model frame, Y up): four influences
// per vertex; uBones holds each joint's 3x4 skinning transform as three rows.
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in uvec4 aJoints;
layout(location = 3) in vec4 aWeights;
uniform vec4 uBones[3 * 64];
uniform vec4 uTruthBones[3 * 64];  // the ground truth's pose, for the error colour map
uniform int uErrorMap;
uniform mat4 uViewProj;
out vec3 vNormal;
out vec3 vWorld;
out float vError;  // metres between this vertex and the same vertex of the ground truth
void main() {
  vec4 r0 = vec4(0.0), r1 = vec4(0.0), r2 = vec4(0.0);
  for (int i = 0; i < 4; ++i) {
    int j = int(aJoints[i]);
    r0 += aWeights[i] * uBones[3 * j];
    r1 += aWeights[i] * uBones[3 * j + 1];
    r2 += aWeights[i] * uBones[3 * j + 2];
  }
  vec4 p = vec4(aPosition, 1.0);
  vWorld = vec3(dot(r0, p), dot(r1, p), dot(r2, p));
  vNormal = vec3(dot(r0.xyz, aNormal), dot(r1.xyz, aNormal), dot(r2.xyz, aNormal));
  vError = 0.0;
  if (uErrorMap != 0) {
    vec4 t0 = vec4(0.0), t1 = vec4(0.0), t2 = vec4(0.0);
    for (int i = 0; i < 4; ++i) {
      int j = int(aJoints[i]);
      t0 += aWeights[i] * uTruthBones[3 * j];
      t1 += aWeights[i] * uTruthBones[3 * j + 1];
      t2 += aWeights[i] * uTruthBones[3 * j + 2];
    }
    vError = distance(vWorld, vec3(dot(t0, p), dot(t1, p), dot(t2, p)));
  }
  gl_Position = uViewProj * vec4(vWorld, 1.0);
}
