#version 330 core
// The depth pre-pass of see-through bodies: body.vert's skinned position only (no normals, no
// error map), so software rasterisers do a fraction of the vertex work.
layout(location = 0) in vec3 aPosition;
layout(location = 2) in uvec4 aJoints;
layout(location = 3) in vec4 aWeights;
uniform vec4 uBones[3 * 64];
uniform mat4 uViewProj;
void main() {
  vec4 r0 = vec4(0.0), r1 = vec4(0.0), r2 = vec4(0.0);
  for (int i = 0; i < 4; ++i) {
    int j = int(aJoints[i]);
    r0 += aWeights[i] * uBones[3 * j];
    r1 += aWeights[i] * uBones[3 * j + 1];
    r2 += aWeights[i] * uBones[3 * j + 2];
  }
  vec4 p = vec4(aPosition, 1.0);
  gl_Position = uViewProj * vec4(dot(r0, p), dot(r1, p), dot(r2, p), 1.0);
}
