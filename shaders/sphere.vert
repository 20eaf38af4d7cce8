#version 330 core
// Instanced marker spheres: a unit sphere scaled and moved per instance (centre xyz, radius w,
// metres), with a colour per instance.
layout(location = 0) in vec3 aPosition;
layout(location = 2) in vec4 aCenterRadius;
layout(location = 3) in vec4 aColor;
uniform mat4 uViewProj;
out vec3 vNormal;
out vec3 vWorld;
out vec4 vColor;
void main() {
  vWorld = aCenterRadius.xyz + aCenterRadius.w * aPosition;
  vNormal = aPosition;
  vColor = aColor;
  gl_Position = uViewProj * vec4(vWorld, 1.0);
}
