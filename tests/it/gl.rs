//! The OpenGL oracle on Mesa (llvmpipe through EGL, headless): the worker
//! draws what it is given through GL's own interface. Under `CI=true` a
//! missing GL fails these tests; elsewhere they skip.

use crate::common;

use std::collections::BTreeMap;
use std::time::Duration;

use shadercheck::gl::{Attribute, GlDraw, GlProfile, Worker};

fn worker() -> Worker {
    Worker::new(
        env!("CARGO_BIN_EXE_shadercheck").into(),
        Duration::from_secs(60),
    )
    .unwrap()
}

/// A triangle covering the frame's top half (clip y >= 0), in a core
/// context.
fn triangle(fragment: &str) -> GlDraw {
    let p = |x: f32, y: f32| [x, y, 0.5, 1.0];
    GlDraw {
        profile: Some(GlProfile::Core),
        vertex: "#version 330 core\nin vec4 pos;\nvoid main() { gl_Position = pos; }\n".into(),
        fragment: fragment.into(),
        attributes: vec![Attribute {
            name: "pos".into(),
            data: [p(-1.0, 0.0), p(3.0, 0.0), p(-1.0, 4.0)].concat(),
        }],
        indices: vec![0, 1, 2],
        values: BTreeMap::from([("FragmentUniforms.tint".into(), vec![0.25, 0.5, 0.75, 1.0])]),
        width: 8,
        height: 4,
        clear: [0.0, 0.0, 0.0, 1.0],
        ..GlDraw::default()
    }
}

#[test]
fn the_worker_draws_through_gl_s_own_interface() {
    if !common::require_gl() {
        return;
    }
    let mut w = worker();
    let f = w
        .draw(&triangle(
            "#version 330 core\nuniform vec4 tint;\nout vec4 c;\nvoid main() { c = tint; }\n",
        ))
        .unwrap();
    assert!(
        f.linked,
        "{} {} {}",
        f.vertex_log, f.fragment_log, f.link_log
    );
    assert!(f.version.contains("Core Profile"), "{}", f.version);
    assert_eq!(f.pixels.len(), 32);
    // Row 0 is the top row (clip y = +1, as wgpu's): the triangle's rows
    // come first, the cleared ones last.
    assert!(
        f.pixels[..16].iter().all(|p| *p == [0.25, 0.5, 0.75, 1.0]),
        "{:?}",
        f.pixels
    );
    assert!(
        f.pixels[16..].iter().all(|p| *p == [0.0, 0.0, 0.0, 1.0]),
        "{:?}",
        f.pixels
    );
    assert!(f.unset.is_empty(), "{:?}", f.unset);
    // A shader the driver refuses: its log, no pixels; the worker goes on.
    let bad = w
        .draw(&triangle(
            "#version 330 core\nout vec4 c;\nvoid main() { c = 1; }\n",
        ))
        .unwrap();
    assert!(!bad.linked && bad.pixels.is_empty());
    assert!(bad.fragment_log.contains("0:3("), "{}", bad.fragment_log);
    let again = w
        .draw(&triangle(
            "#version 330 core\nuniform vec4 tint;\nout vec4 c;\nvoid main() { c = tint; }\n",
        ))
        .unwrap();
    assert_eq!(again.pixels[0], [0.25, 0.5, 0.75, 1.0]);
}

/// GL 2.1's fixed-function state reaches a compatibility context's shader
/// (`gl_LightSource`, `gl_FrontMaterial`, `gl_Vertex`), and one worker
/// moves between that context and a core one.
#[test]
fn fixed_function_state_and_both_profiles_in_one_worker() {
    use shadercheck::gl::{FixedState, GlLight, GlMaterial};
    if !common::require_gl() {
        return;
    }
    let light = GlLight {
        diffuse: [0.5, 0.25, 1.0, 1.0],
        ..GlLight::default()
    };
    let mut legacy = GlDraw {
        profile: Some(GlProfile::Compatibility),
        vertex: "#version 120\nvoid main() { gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex; }\n"
            .into(),
        fragment: "#version 120\nvoid main() {\n  gl_FragColor = gl_LightSource[1].diffuse * gl_FrontMaterial.diffuse;\n}\n"
            .into(),
        fixed: Some(FixedState {
            lights: vec![GlLight::default(), light],
            material: GlMaterial {
                diffuse: [1.0, 1.0, 0.5, 1.0],
                ..GlMaterial::default()
            },
            ..FixedState::default()
        }),
        ..triangle("")
    };
    legacy.attributes[0].name = "gl_Vertex".into();
    let mut w = worker();
    for _ in 0..2 {
        let f = w.draw(&legacy).unwrap();
        assert!(f.linked, "{} {}", f.vertex_log, f.fragment_log);
        assert!(f.version.contains("Compatibility"), "{}", f.version);
        assert_eq!(f.pixels[0], [0.5, 0.25, 0.5, 1.0], "{:?}", f.unset);
        let core = w
            .draw(&triangle(
                "#version 330 core\nuniform vec4 tint;\nout vec4 c;\nvoid main() { c = tint; }\n",
            ))
            .unwrap();
        assert_eq!(core.pixels[0], [0.25, 0.5, 0.75, 1.0]);
    }
}
