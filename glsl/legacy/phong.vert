#version 120
// Per-pixel lighting's vertex stage: the camera-space normal and the vector
// to the eye, interpolated.
varying vec3 normal;
varying vec3 eye;

void main() {
    normal = normalize(gl_NormalMatrix * gl_Normal);
    eye = -vec3(gl_ModelViewMatrix * gl_Vertex);
    gl_Position = ftransform();
}
