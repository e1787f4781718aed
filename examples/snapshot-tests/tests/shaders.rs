//! A user's snapshot tests: each shader's WGSL, what translating it told
//! the user, and a scene that must pass on the GPU.

use shadercheck::testing;

#[test]
fn the_vertex_shader_s_wgsl() {
    insta::assert_snapshot!(testing::wgsl("shaders/basic.vert"));
}

#[test]
fn the_fragment_shader_s_wgsl() {
    insta::assert_snapshot!(testing::wgsl("shaders/basic.frag"));
}

#[test]
fn translating_the_fragment_shader_warns_of_nothing() {
    assert_eq!(testing::diagnostics("shaders/basic.frag"), "");
}

#[test]
fn the_lambert_sphere_passes_on_the_gpu() {
    insta::assert_json_snapshot!(testing::check("shaders/lambert.toml"));
}
