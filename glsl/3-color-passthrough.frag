#version 330

in Data {
    vec4 color;
} DataIn;

out vec4 colorOut;

void main() {

    colorOut = vec4(DataIn.color);
}
