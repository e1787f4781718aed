#version 330

// The pass-through fragment stage of a flat program: the colour of the
// triangle's provoking vertex, not interpolated.
flat in vec4 color;

out vec4 colorOut;

void main() {
    colorOut = color;
}
