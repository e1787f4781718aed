#version 110
// The interpolated colour, as fixed-function GL writes it.
void main() {
    gl_FragColor = gl_Color;
}
